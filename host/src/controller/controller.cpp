#include "controller/controller.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>

#include <Eigen/SVD>

#include "controller/rt_loop.hpp"
#include "model/chain.hpp"
#include "util/errors.hpp"
#include "util/random.hpp"

namespace rcal {

// --- Trajectory ---------------------------------------------------------------------

namespace {

// The smallest singular value of the task Jacobian at q [m/rad, rotation rows weighted
// 1 m/rad], as the correction sees it: the tool point's rows for G = 3, plus the
// rotation about the tool's x and y axes for G = 5, plus all rotation for G = 6;
// min(G, n) values.
double smallest_singular_value(const rcal_model_t& model, rcal_data_t& data, const int g, const double* q)
{
    rcal_real_t qr[RCAL_MAX_JOINTS] = {};
    for (uint32_t i = 0; i < model.joint_count; ++i) {
        qr[i] = static_cast<rcal_real_t>(q[i]);
    }
    if (rcal_compute_jacobian(&model, &data, qr) != RCAL_OK) {
        return 0.0;
    }
    const auto n = static_cast<Eigen::Index>(model.joint_count);
    Eigen::MatrixXd J6(6, n);
    for (Eigen::Index r = 0; r < 6; ++r) {
        for (Eigen::Index c = 0; c < n; ++c) {
            J6(r, c) = static_cast<double>(data.world_J_tool[r * RCAL_JACOBIAN_STRIDE + c]);
        }
    }
    Eigen::MatrixXd J(g, n);
    J.topRows(3) = J6.topRows(3);
    if (g == 5) {
        const rcal_transform_t& tool = data.world_T_tool;
        const Eigen::RowVector3d x(tool.R[0], tool.R[3], tool.R[6]);
        const Eigen::RowVector3d y(tool.R[1], tool.R[4], tool.R[7]);
        J.row(3) = x * J6.bottomRows(3);
        J.row(4) = y * J6.bottomRows(3);
    } else if (g == 6) {
        J.bottomRows(3) = J6.bottomRows(3);
    }
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
    return sv[sv.size() - 1];
}

}  // namespace

Trajectory::Trajectory(const Robot& robot)
{
    const rcal_model_t model = nominal_chain(robot).compile();
    rcal_data_t data;
    rcal_data_init(&data, &model);
    const size_t n = static_cast<size_t>(robot.joint_count());
    std::vector<double> lo(n), hi(n);
    for (size_t i = 0; i < n; ++i) {
        const JointDesc& j = robot.joints[i];
        const double margin = 0.15 * (j.upper - j.lower);
        lo[i] = j.lower + margin;
        hi[i] = j.upper - margin;
        double amplitude = 0.1 * (j.upper - j.lower);
        if (j.type == JointType::Revolute) {
            amplitude = std::min(amplitude, 20.0 * kRadPerDeg);
        }
        amplitude_.push_back(amplitude);
        omega_.push_back(2.0 * M_PI * (0.1 + 0.02 * static_cast<double>(i)));
    }
    // The home: of 4000 random configurations within the limits (deterministic), the
    // one farthest from a singularity.
    Rng rng(1);
    std::vector<double> q(n);
    double best = -1.0;
    for (int k = 0; k < 4000; ++k) {
        for (size_t i = 0; i < n; ++i) {
            q[i] = rng.uniform(lo[i], hi[i]);
        }
        const double sigma = smallest_singular_value(model, data, robot.G(), q.data());
        if (sigma > best) {
            best = sigma;
            middle_ = q;
        }
    }
    // The motion about it must stay well away from singularities too: halve the
    // amplitudes until a minute of the trajectory keeps half the home's margin.
    for (int attempt = 0; attempt < 6; ++attempt) {
        double worst = best;
        for (int k = 0; k < 1200 && worst >= 0.5 * best; ++k) {
            at(0.05 * k, q.data());
            worst = std::min(worst, smallest_singular_value(model, data, robot.G(), q.data()));
        }
        if (worst >= 0.5 * best) {
            break;
        }
        for (double& a : amplitude_) {
            a *= 0.5;
        }
    }
}

void Trajectory::at(const double t_s, double* const q) const
{
    for (size_t i = 0; i < middle_.size(); ++i) {
        q[i] = middle_[i] + amplitude_[i] * std::sin(omega_[i] * t_s);
    }
}

// --- Controller -----------------------------------------------------------------------

const std::array<const char*, 8>& reject_reason_names()
{
    static const std::array<const char*, 8> names = {"format", "version", "auth",     "replay",
                                                     "robot",  "invalid", "reserved", "other"};
    return names;
}

struct Controller::State {
    rcal_slot_t slot;
    rcal_hmac_key_t key;
    rcal_link_t link;
    rcal_correction_config_t config;
    rcal_correction_data_t work;
    // Published by the link's thread after each message, read by any.
    std::atomic<std::uint64_t> received{0};
    std::atomic<std::uint64_t> accepted{0};
    std::array<std::atomic<std::uint64_t>, 8> rejected{};
    std::atomic<std::uint64_t> busy{0};
    std::atomic<std::int32_t> last_error{0};
    std::atomic<std::uint64_t> targets{0};
    std::atomic<std::uint64_t> bad_targets{0};
    std::atomic<std::int64_t> receive_sum_ns{0};
    std::atomic<std::int64_t> receive_cpu_sum_ns{0};
    std::atomic<std::int64_t> receive_max_ns{0};
    // The newest joint target, from the link's thread to the loop's.
    Mailbox<std::array<double, 8>> target;
    // The loop's own.
    std::array<double, 8> current_target{};
    std::array<double, 8> last_command{};
    bool commanded = false;
};

namespace {

// Between install attempts while the loop holds the spare buffer: it does so for one
// correction (a few us), so 50 us is plenty and 20 attempts span one 1 kHz cycle.
void wait_50us(void*)
{
    const timespec ts{0, 50'000};
    nanosleep(&ts, nullptr);
}

}  // namespace

Controller::Controller(const Robot& robot, const std::vector<std::uint8_t>& key,
                       const rcal_calibration_limits_t& limits, const bool external_targets, const double rate_hz,
                       const std::optional<double> max_correction_rate)
    : robot_(nominal_chain(robot).compile()),
      model_hash_(rcal::model_hash(robot)),
      external_targets_(external_targets),
      trajectory_(robot),
      state_(std::make_unique<State>())
{
    State& s = *state_;
    const rcal_status_t st = rcal_slot_init(&s.slot, &robot_, model_hash_, &limits);
    if (st != RCAL_OK) {
        throw InputError(std::string("cannot run a controller for ") + robot.name + ": " + rcal_status_str(st) +
                         (st == RCAL_E_ARG ? " (the calibration limits must be positive, rotation below 180 deg)" : ""));
    }
    rcal_hmac_key_init(&s.key, key.data(), key.size());
    rcal_link_init(&s.link, &s.slot, &s.key, wait_50us, nullptr);
    try {
        s.config = correction_config(rate_hz, max_correction_rate);
    } catch (const ComputeError& e) {
        throw InputError(std::string("cannot run a controller: ") + e.what());
    }
    change_limit_ = static_cast<double>(s.config.max_correction_rate) * static_cast<double>(s.config.period);
    rcal_correction_data_init(&s.work, &robot_);
    const std::vector<double>& home = trajectory_.home();
    std::copy(home.begin(), home.end(), s.current_target.begin());
}

Controller::~Controller() = default;

rcal_status_t Controller::receive_calibration(const std::uint8_t* const data, const std::size_t size)
{
    State& s = *state_;
    // The CPU window inside the wall window, so the CPU time can never include the
    // wall clock's own reads (a syscall where the vDSO falls back on a busy VM).
    const std::int64_t start = monotonic_ns();
    const std::int64_t cpu_start = thread_cpu_ns();
    const rcal_status_t st = rcal_link_receive(&s.link, data, size);
    const std::int64_t cpu = thread_cpu_ns() - cpu_start;
    const std::int64_t took = monotonic_ns() - start;
    const rcal_link_counters_t& c = s.link.counters;
    s.received.store(c.received, std::memory_order_relaxed);
    s.accepted.store(c.accepted, std::memory_order_relaxed);
    for (size_t i = 0; i < 8; ++i) {
        s.rejected[i].store(c.rejected[i], std::memory_order_relaxed);
    }
    s.busy.store(c.busy, std::memory_order_relaxed);
    s.last_error.store(c.last_error, std::memory_order_relaxed);
    s.receive_sum_ns.fetch_add(took, std::memory_order_relaxed);
    s.receive_cpu_sum_ns.fetch_add(cpu, std::memory_order_relaxed);
    if (took > s.receive_max_ns.load(std::memory_order_relaxed)) {
        s.receive_max_ns.store(took, std::memory_order_relaxed);
    }
    return st;
}

bool Controller::receive_target(const std::uint8_t* const data, const std::size_t size)
{
    State& s = *state_;
    JointTarget t;
    bool ok = decode_target(data, size, &t) && t.joint_count == joint_count();
    for (int i = 0; ok && i < joint_count(); ++i) {
        ok = std::isfinite(t.q_target[static_cast<size_t>(i)]);
    }
    if (!ok) {
        s.bad_targets.fetch_add(1, std::memory_order_relaxed);
        return false;
    }
    s.target.write(t.q_target);
    s.targets.fetch_add(1, std::memory_order_relaxed);
    return true;
}

LinkCounters Controller::link_counters() const
{
    const State& s = *state_;
    LinkCounters c;
    c.received = s.received.load(std::memory_order_relaxed);
    c.accepted = s.accepted.load(std::memory_order_relaxed);
    for (size_t i = 0; i < 8; ++i) {
        c.rejected[i] = s.rejected[i].load(std::memory_order_relaxed);
    }
    c.busy = s.busy.load(std::memory_order_relaxed);
    c.last_error = s.last_error.load(std::memory_order_relaxed);
    c.targets = s.targets.load(std::memory_order_relaxed);
    c.bad_targets = s.bad_targets.load(std::memory_order_relaxed);
    if (c.received > 0) {
        const double per_message_us = 1e-3 / static_cast<double>(c.received);
        c.receive_mean_us = static_cast<double>(s.receive_sum_ns.load(std::memory_order_relaxed)) * per_message_us;
        c.receive_cpu_mean_us = static_cast<double>(s.receive_cpu_sum_ns.load(std::memory_order_relaxed)) * per_message_us;
    }
    c.receive_max_us = static_cast<double>(s.receive_max_ns.load(std::memory_order_relaxed)) * 1e-3;
    return c;
}

void Controller::step(const double t_s, TickRecord* const record)
{
    State& s = *state_;
    const size_t n = robot_.joint_count;
    std::array<double, 8> q_d{};
    if (external_targets_) {
        (void)s.target.read(&s.current_target);
        q_d = s.current_target;
    } else {
        trajectory_.at(t_s, q_d.data());
    }
    rcal_real_t in[RCAL_MAX_JOINTS] = {};
    rcal_real_t out[RCAL_MAX_JOINTS] = {};
    for (size_t i = 0; i < n; ++i) {
        in[i] = static_cast<rcal_real_t>(q_d[i]);
    }
    const std::int64_t start = monotonic_ns();
    const rcal_calibration_t* const cal = rcal_slot_acquire(&s.slot);
    const rcal_status_t st = rcal_correct_joints_tracking(cal, &s.config, &s.work, in, out);
    const std::uint64_t sequence = cal->sequence;
    rcal_slot_release(&s.slot, cal);
    record->correction_ns = monotonic_ns() - start;
    if (st == RCAL_E_NONFINITE || st == RCAL_E_ARG || st == RCAL_E_JOINT_LIMIT) {
        // q_c untouched: keep the previous command (the home position at first).
        record->correction_change = 0.0;
        record->rate_limited = false;
        record->forced = false;
        if (!s.commanded) {
            std::copy(trajectory_.home().begin(), trajectory_.home().end(), s.last_command.begin());
        }
    } else {
        for (size_t i = 0; i < n; ++i) {
            s.last_command[i] = static_cast<double>(out[i]);
        }
        s.commanded = true;
        record->correction_change = static_cast<double>(s.work.tracking.max_change);
        record->rate_limited = s.work.tracking.lag > 0;
        record->forced = s.work.tracking.forced;
    }
    record->q_target = q_d;
    record->q_corrected = s.last_command;
    record->status = st;
    record->sequence = sequence;
    record->joint_count = static_cast<std::uint32_t>(n);
}

// --- ToolError ------------------------------------------------------------------------

ToolError::ToolError(const rcal_model_t& nominal, const rcal_model_t& truth) : nominal_(nominal), truth_(truth)
{
    rcal_data_init(&data_, &nominal_);
}

double ToolError::of(const TickRecord& r)
{
    rcal_real_t q_d[RCAL_MAX_JOINTS] = {};
    rcal_real_t q_c[RCAL_MAX_JOINTS] = {};
    for (size_t i = 0; i < nominal_.joint_count; ++i) {
        q_d[i] = static_cast<rcal_real_t>(r.q_target[i]);
        q_c[i] = static_cast<rcal_real_t>(r.q_corrected[i]);
    }
    if (rcal_compute_fk(&nominal_, &data_, q_d) != RCAL_OK) {
        return -1.0;
    }
    const rcal_transform_t promised = *rcal_get_tool_pose(&data_);
    if (rcal_compute_fk(&truth_, &data_, q_c) != RCAL_OK) {
        return -1.0;
    }
    const rcal_transform_t& reached = *rcal_get_tool_pose(&data_);
    return 1e3 * std::hypot(reached.p[0] - promised.p[0], reached.p[1] - promised.p[1], reached.p[2] - promised.p[2]);
}

// --- StatusReporter --------------------------------------------------------------------

StatusReporter::StatusReporter(const std::uint64_t model_hash, const double change_limit)
    : model_hash_(model_hash), change_limit_(change_limit)
{
}

void StatusReporter::add(const TickRecord& r, const double tool_error_mm)
{
    ControllerTotals& t = totals_;
    ++t.ticks;
    t.missed = r.missed;
    t.jitter.add(r.late_ns);
    t.correction.add(r.correction_ns);
    if (r.period_ns > 0) {
        t.period.add(r.period_ns);
        interval_period_sum_ns_ += static_cast<double>(r.period_ns);
        ++interval_periods_;
    }
    switch (r.status) {
    case RCAL_OK:
        ++t.converged;
        break;
    case RCAL_E_ORIENTATION_LIMITED:
        ++t.orientation_limited;
        break;
    case RCAL_E_CLAMPED:
        ++t.clamped;
        break;
    case RCAL_E_SINGULAR:
        ++t.singular;
        break;
    case RCAL_E_NOT_CONVERGED:
        ++t.not_converged;
        break;
    default:
        ++t.invalid;
        break;
    }
    if (r.sequence != t.active_sequence) {
        t.active_sequence = r.sequence;
        t.active_since_utime = r.sequence == 0 ? 0 : r.utime;
    }
    if (t.first_utime == 0) {
        t.first_utime = r.utime;
    }
    t.last_utime = r.utime;
    t.correction_change_max = std::max(t.correction_change_max, r.correction_change);
    t.rate_limited += r.rate_limited ? 1U : 0U;
    t.forced += r.forced ? 1U : 0U;
    interval_change_max_ = std::max(interval_change_max_, r.correction_change);
    interval_jitter_.add(r.late_ns);
    interval_correction_sum_ns_ += static_cast<double>(r.correction_ns);
    ++interval_ticks_;
    if (tool_error_mm >= 0.0) {
        interval_error_sum_ += tool_error_mm;
        interval_error_max_ = std::max(interval_error_max_, tool_error_mm);
        ++interval_errors_;
    }
}

ControllerStatus StatusReporter::report(const std::int64_t utime, const LinkCounters& link)
{
    ControllerStatus s;
    s.utime = utime;
    s.active_sequence = static_cast<std::int64_t>(totals_.active_sequence);
    s.model_hash = model_hash_;
    s.accepted = static_cast<std::int64_t>(link.accepted);
    for (size_t i = 0; i < 8; ++i) {
        s.rejected[i] = static_cast<std::int64_t>(link.rejected[i]);
    }
    s.last_error = link.last_error;
    s.ticks = static_cast<std::int64_t>(totals_.ticks);
    s.period_mean_us =
        interval_periods_ == 0 ? 0.0 : interval_period_sum_ns_ * 1e-3 / static_cast<double>(interval_periods_);
    s.jitter_p99_us = interval_jitter_.percentile_us(0.99);
    s.jitter_max_us = totals_.jitter.max_us();
    s.missed_deadlines = static_cast<std::int64_t>(totals_.missed);
    s.correction_mean_us =
        interval_ticks_ == 0 ? 0.0 : interval_correction_sum_ns_ * 1e-3 / static_cast<double>(interval_ticks_);
    s.correction_max_us = totals_.correction.max_us();
    s.active_since_utime = totals_.active_since_utime;
    s.correction_change_max = interval_change_max_;
    s.correction_change_limit = change_limit_;
    if (interval_errors_ > 0) {
        s.tool_error_mean_mm = interval_error_sum_ / static_cast<double>(interval_errors_);
        s.tool_error_max_mm = interval_error_max_;
        totals_.tool_error_mean_mm = s.tool_error_mean_mm;
        totals_.tool_error_max_mm = s.tool_error_max_mm;
    }
    interval_jitter_.clear();
    interval_change_max_ = 0.0;
    interval_period_sum_ns_ = 0.0;
    interval_periods_ = 0;
    interval_correction_sum_ns_ = 0.0;
    interval_ticks_ = 0;
    interval_error_sum_ = 0.0;
    interval_error_max_ = -1.0;
    interval_errors_ = 0;
    return s;
}

// --- summary ----------------------------------------------------------------------------

std::string utc_text(const std::int64_t utime_us)
{
    const std::time_t t = static_cast<std::time_t>(utime_us / 1000000);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[48];
    std::snprintf(buf, sizeof(buf), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                  tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>((utime_us / 1000) % 1000));
    return buf;
}

std::string format_summary(const SummaryInfo& info, const ControllerTotals& t, const LinkCounters& link)
{
    char line[256];
    std::ostringstream o;
    const double seconds = t.ticks > 1 ? static_cast<double>(t.last_utime - t.first_utime) * 1e-6 : 0.0;
    std::snprintf(line, sizeof(line), "rcal-controller summary: %s (model hash %s), %.0f Hz, %.2f s, %s\n",
                  info.robot.c_str(), model_hash_text(info.model_hash).c_str(), info.rate_hz, seconds,
                  info.realtime.c_str());
    o << line;
    std::snprintf(line, sizeof(line), "  ticks             %llu, missed deadlines %llu\n",
                  static_cast<unsigned long long>(t.ticks), static_cast<unsigned long long>(t.missed));
    o << line;
    std::snprintf(line, sizeof(line), "  loop jitter       p50 %.1f us, p99 %.1f us, max %.1f us (period mean %.2f us)\n",
                  t.jitter.percentile_us(0.5), t.jitter.percentile_us(0.99), t.jitter.max_us(), t.period.mean_us());
    o << line;
    std::snprintf(line, sizeof(line),
                  "  correction        mean %.2f us, p99 %.2f us, max %.2f us (converged %llu, orientation "
                  "limited %llu, clamped %llu, singular %llu, not converged %llu, invalid %llu)\n",
                  t.correction.mean_us(), t.correction.percentile_us(0.99), t.correction.max_us(),
                  static_cast<unsigned long long>(t.converged), static_cast<unsigned long long>(t.orientation_limited),
                  static_cast<unsigned long long>(t.clamped),
                  static_cast<unsigned long long>(t.singular), static_cast<unsigned long long>(t.not_converged),
                  static_cast<unsigned long long>(t.invalid));
    o << line;
    std::snprintf(line, sizeof(line),
                  "  correction change largest %.3g mrad per tick (rate limit %.3g mrad per tick), %llu ticks rate "
                  "limited, %llu held by a joint limit\n",
                  1e3 * t.correction_change_max, 1e3 * info.change_limit, static_cast<unsigned long long>(t.rate_limited),
                  static_cast<unsigned long long>(t.forced));
    o << line;
    std::uint64_t rejected = 0;
    std::string reasons;
    for (size_t i = 0; i < 8; ++i) {
        rejected += link.rejected[i];
        if (i != 6) {  // reserved
            reasons += (reasons.empty() ? "" : ", ") + std::string(reject_reason_names()[i]) + " " +
                       std::to_string(link.rejected[i]);
        }
    }
    std::snprintf(line, sizeof(line), "  calibrations      received %llu: accepted %llu, rejected %llu (%s)\n",
                  static_cast<unsigned long long>(link.received), static_cast<unsigned long long>(link.accepted),
                  static_cast<unsigned long long>(rejected), reasons.c_str());
    o << line;
    if (link.received > 0) {
        std::snprintf(line, sizeof(line),
                      "  receive           decode + verify + install: mean %.1f us CPU; wall time mean %.1f us, max %.1f us "
                      "(%llu busy retries)%s%s\n",
                      link.receive_cpu_mean_us, link.receive_mean_us, link.receive_max_us,
                      static_cast<unsigned long long>(link.busy),
                      link.last_error != 0 ? "; last rejection: " : "",
                      link.last_error != 0 ? rcal_status_str(static_cast<rcal_status_t>(link.last_error)) : "");
        o << line;
    }
    if (t.active_sequence == 0) {
        o << "  active sequence   0 (no calibration: nominal chain)\n";
    } else {
        std::snprintf(line, sizeof(line), "  active sequence   %llu (since %s)\n",
                      static_cast<unsigned long long>(t.active_sequence), utc_text(t.active_since_utime).c_str());
        o << line;
    }
    if (info.truth) {
        std::snprintf(line, sizeof(line), "  tool error        mean %.3g mm, max %.3g mm (simulated truth, last interval)\n",
                      t.tool_error_mean_mm, t.tool_error_max_mm);
        o << line;
    }
    if (!info.command_channel.empty()) {
        std::snprintf(line, sizeof(line), "  commands          %llu published on %s",
                      static_cast<unsigned long long>(info.commands), info.command_channel.c_str());
        o << line;
    } else {
        o << "  commands          not published";
    }
    if (link.targets + link.bad_targets > 0) {
        o << "; targets received " << link.targets << " (" << link.bad_targets << " refused)";
    }
    o << "; " << info.dropped << " tick records dropped\n";
    return o.str();
}

}  // namespace rcal
