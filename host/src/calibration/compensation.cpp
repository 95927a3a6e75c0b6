#include "calibration/compensation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "calibration/firmware_record.hpp"
#include "model/chain.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {

rcal_calibration_t calibration_record(const Calibration& cal, const Robot& robot, const std::string& cal_file)
{
    check_calibration_matches(cal, robot, cal_file);
    const rcal_model_t controller = nominal_chain(robot).compile();
    const rcal_calibration_t record = firmware_record(cal);
    rcal_calibration_limits_t limits;
    rcal_calibration_limits_init(&limits);
    // check_calibration_matches has compared the model hashes: the record's is the robot's.
    const rcal_status_t s = rcal_calibration_validate(&record, &controller, record.model_hash, &limits);
    if (s == RCAL_E_BOUNDS) {
        throw InputError(cal_file + ": a controller would reject this calibration: it moves a link by more than " +
                         "25 mm or 3 deg from the nominal chain (rcal_calibration_validate: " + rcal_status_str(s) +
                         ")");
    }
    if (s != RCAL_OK) {
        throw InputError(cal_file + ": a controller would reject this calibration (rcal_calibration_validate: " +
                         rcal_status_str(s) + ")");
    }
    return record;
}

rcal_correction_config_t correction_config(const double rate_hz, const std::optional<double> max_correction_rate)
{
    rcal_correction_config_t config;
    rcal_correction_config_init(&config);
    if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
        throw ComputeError("the loop rate must be positive and finite, not " + fmt("%g", rate_hz) + " Hz");
    }
    config.period = static_cast<rcal_real_t>(1.0 / rate_hz);
    if (max_correction_rate) {
        if (!(*max_correction_rate > 0.0) || !std::isfinite(*max_correction_rate)) {
            throw ComputeError("the correction's rate limit must be positive and finite, not " +
                               fmt("%g", *max_correction_rate) + " rad/s");
        }
        config.max_correction_rate = static_cast<rcal_real_t>(*max_correction_rate);
    }
    if (rcal_correction_config_validate(&config) != RCAL_OK) {
        throw ComputeError("the correction's rate limit per tick (" +
                           fmt("%g", static_cast<double>(config.max_correction_rate)) + " rad/s at " +
                           fmt("%g", rate_hz) + " Hz) is too small or too large to represent");
    }
    return config;
}

double default_max_correction_rate()
{
    rcal_correction_config_t config;
    rcal_correction_config_init(&config);
    return static_cast<double>(config.max_correction_rate);
}

Compensated compensate(const rcal_calibration_t& record, const Robot& robot, const Eigen::VectorXd& q_d,
                       const rcal_correction_config_t& config, const bool tracking, rcal_correction_data_t& data)
{
    const Eigen::VectorXd q_si = joints_to_si(robot, q_d);
    const size_t n = static_cast<size_t>(q_si.size());
    rcal_real_t in[RCAL_MAX_JOINTS];
    rcal_real_t out[RCAL_MAX_JOINTS];
    for (size_t i = 0; i < n; ++i) {
        in[i] = static_cast<rcal_real_t>(q_si[static_cast<Eigen::Index>(i)]);
    }
    Compensated c;
    c.status = tracking ? rcal_correct_joints_tracking(&record, &config, &data, in, out)
                        : rcal_correct_joints(&record, &config, &data, in, out);
    c.rate_limited = tracking && data.tracking.lag > 0;
    c.forced = tracking && data.tracking.forced;
    if (c.status == RCAL_E_JOINT_LIMIT) {
        throw ComputeError("the joint target is beyond the robot's joint limits (rcal_correct_joints: " +
                           std::string(rcal_status_str(c.status)) + ")");
    }
    if (c.status == RCAL_E_NONFINITE || c.status == RCAL_E_ARG) {
        throw ComputeError(std::string("the correction failed: ") + rcal_status_str(c.status));
    }
    Eigen::VectorXd q_c_si(q_si.size());
    for (size_t i = 0; i < n; ++i) {
        q_c_si[static_cast<Eigen::Index>(i)] = static_cast<double>(out[i]);
    }
    c.q = joints_from_si(robot, q_c_si);
    return c;
}

Compensated compensate(const rcal_calibration_t& record, const Robot& robot, const Eigen::VectorXd& q_d,
                       rcal_correction_data_t& data)
{
    return compensate(record, robot, q_d, correction_config(kDefaultLoopRateHz), false, data);
}

void tally(CompensationSummary& summary, const Robot& robot, const Eigen::VectorXd& q_d, const Compensated& c)
{
    ++summary.rows;
    summary.rate_limited += c.rate_limited ? 1U : 0U;
    summary.forced += c.forced ? 1U : 0U;
    const Eigen::VectorXd delta = c.q - q_d;
    summary.converged += (c.status == RCAL_OK) ? 1U : 0U;
    summary.orientation_limited += (c.status == RCAL_E_ORIENTATION_LIMITED) ? 1U : 0U;
    summary.clamped += (c.status == RCAL_E_CLAMPED) ? 1U : 0U;
    summary.singular += (c.status == RCAL_E_SINGULAR) ? 1U : 0U;
    summary.not_converged += (c.status == RCAL_E_NOT_CONVERGED) ? 1U : 0U;
    for (int i = 0; i < robot.joint_count(); ++i) {
        const double d = std::fabs(c.q[i] - q_d[i]);
        double& worst = (robot.joints[static_cast<size_t>(i)].type == JointType::Revolute) ? summary.max_revolute
                                                                                            : summary.max_prismatic;
        worst = std::max(worst, d);
        if (summary.previous.size() == delta.size()) {
            double& step = (robot.joints[static_cast<size_t>(i)].type == JointType::Revolute) ? summary.max_step_revolute
                                                                                               : summary.max_step_prismatic;
            step = std::max(step, std::fabs(delta[i] - summary.previous[i]));
        }
    }
    summary.previous = delta;
}

std::string status_word(const rcal_status_t status)
{
    switch (status) {
    case RCAL_OK:
        return "converged";
    case RCAL_E_ORIENTATION_LIMITED:
        return "orientation_limited";
    case RCAL_E_CLAMPED:
        return "clamped";
    case RCAL_E_SINGULAR:
        return "singular";
    case RCAL_E_NOT_CONVERGED:
        return "not_converged";
    default:
        return "invalid";
    }
}

namespace {

std::string num17(const double v)
{
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g", v);
    return buf;
}

}  // namespace

CompensationTable compensate_table(const rcal_calibration_t& record, const Robot& robot, const CsvTable& targets,
                                   const rcal_correction_config_t& config, const bool trajectory, const double rate_hz,
                                   const std::string& cal_file, const int task_dim)
{
    const int n = robot.joint_count();
    std::vector<size_t> cols;
    for (int i = 0; i < n; ++i) {
        cols.push_back(targets.require("q" + std::to_string(i + 1)));
    }
    const auto id_col = targets.find("id");

    static rcal_correction_data_t data;  // large; one per process is plenty
    rcal_correction_data_init(&data, &record.nominal);
    std::ostringstream out;
    out << "# rcal compensate: corrected joint commands for " << robot.name << " (" << robot.joint_string()
        << "), calibration " << cal_file << ", G = " << task_dim << "; units " << robot.units.length << ", "
        << robot.units.angle;
    if (trajectory) {
        out << "; a trajectory of ticks at " << rate_hz << " Hz, rate-limited tracking mode (at most "
            << static_cast<double>(config.max_correction_rate) << " rad/s)";
    }
    out << "\n";
    out << (id_col ? "id," : "");
    for (int i = 0; i < n; ++i) {
        out << "q" << (i + 1) << ",";
    }
    out << "status\n";
    CompensationTable table;
    CompensationSummary& summary = table.summary;
    if (trajectory) {
        summary.previous = Eigen::VectorXd::Zero(n);  // the loop starts from no correction
    }
    for (size_t row = 0; row < targets.rows(); ++row) {
        Eigen::VectorXd q_d(n);
        for (int i = 0; i < n; ++i) {
            q_d[i] = targets.number(row, cols[static_cast<size_t>(i)]);
        }
        Compensated c;
        try {
            c = compensate(record, robot, q_d, config, trajectory, data);
        } catch (const ComputeError& e) {
            throw InputError(targets.file(), targets.line(row), e.what());
        }
        tally(summary, robot, q_d, c);
        if (id_col) {
            out << targets.text(row, *id_col) << ",";
        }
        for (int i = 0; i < n; ++i) {
            out << num17(c.q[i]) << ",";
        }
        out << status_word(c.status) << "\n";
    }
    table.csv = out.str();
    return table;
}

std::string format_compensation_summary(const CompensationSummary& summary, const Robot& robot, const bool trajectory,
                                        const double rate_hz, const rcal_correction_config_t& config)
{
    std::string text;
    char line[320];
    std::snprintf(line, sizeof(line),
                  "rcal compensate: %zu rows: %zu converged, %zu orientation limited, %zu clamped, %zu singular, "
                  "%zu not converged; max |q_c - q_d| %.6g %s (revolute), %.6g %s (prismatic)\n",
                  summary.rows, summary.converged, summary.orientation_limited, summary.clamped, summary.singular,
                  summary.not_converged,
                  summary.max_revolute, robot.units.angle.c_str(), summary.max_prismatic, robot.units.length.c_str());
    text += line;
    std::snprintf(line, sizeof(line), "rcal compensate: largest change of q_c - q_d from one row to the next %.6g %s "
                                      "(revolute), %.6g %s (prismatic)",
                  summary.max_step_revolute, robot.units.angle.c_str(), summary.max_step_prismatic,
                  robot.units.length.c_str());
    text += line;
    if (trajectory) {
        const double limit = static_cast<double>(config.max_correction_rate) * static_cast<double>(config.period);
        std::snprintf(line, sizeof(line), "; tracking at %g Hz: limit %.6g %s per row, %zu rows rate limited, %zu "
                                          "held by a joint limit",
                      rate_hz, limit / robot.units.angle_to_si, robot.units.angle.c_str(), summary.rate_limited,
                      summary.forced);
        text += line;
    }
    return text + "\n";
}

}  // namespace rcal
