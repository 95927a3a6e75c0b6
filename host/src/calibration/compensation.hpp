// Joint compensation on the host (`rcal compensate`): the firmware's own correction
// (rcal_correct_joints, the same C library a controller links) applied to a table of
// nominal joint targets, with the controller's own acceptance check on the
// calibration first.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calibration/calibration_file.hpp"
#include "model/robot.hpp"
#include "util/csv.hpp"
#include "rcal/rcal_calibration.h"
#include "rcal/rcal_correction.h"

namespace rcal {

/// The firmware calibration record a controller of robot would install for cal: its
/// chains (already in the robot's frame), task_dim, joint limits, the model hash in two
/// halves, the default per-joint correction bounds. Throws InputError naming cal_file, with the firmware's reason, when
/// rcal_calibration_validate (what rcal_slot_install runs) rejects it against the
/// chain compiled from robot and the default limits.
rcal_calibration_t calibration_record(const Calibration& cal, const Robot& robot, const std::string& cal_file);

/// The control loop's rate when none is given [Hz]: rcal-controller's --rate and
/// `rcal compensate --trajectory --rate`.
inline constexpr double kDefaultLoopRateHz = 1000.0;

/// The firmware's default correction settings (rcal_correction_config_init, where every
/// default lives), with the loop period 1 / rate_hz for tracking mode and, where given,
/// max_correction_rate [rad/s revolute, m/s prismatic: SI, whatever the robot's units]
/// in place of the firmware's default (0.5). Throws ComputeError naming the value when
/// rcal_correction_config_validate refuses them (a rate or limit that is not positive
/// and finite, or whose per-tick product max_correction_rate / rate_hz is 0 or not
/// finite).
rcal_correction_config_t correction_config(double rate_hz, std::optional<double> max_correction_rate = std::nullopt);

/// The firmware's default rate limit of the correction in tracking mode
/// (rcal_correction_config_init's max_correction_rate) [rad/s revolute, m/s prismatic]:
/// for help texts, which must not restate it.
double default_max_correction_rate();

/// One corrected target.
struct Compensated {
    Eigen::VectorXd q;                ///< corrected joint command, robot file units
    rcal_status_t status = RCAL_E_ARG;  ///< rcal_correct_joints' status
    bool rate_limited = false;  ///< tracking: q_c lags behind the stateless answer
    bool forced = false;        ///< tracking: a joint limit forced a change beyond the rate
};

struct CompensationSummary {
    size_t rows = 0;
    size_t rate_limited = 0;  ///< rows whose output lagged behind the stateless answer (tracking)
    size_t forced = 0;        ///< rows where a joint limit forced a change beyond the rate (tracking)
    size_t converged = 0;
    size_t orientation_limited = 0;
    size_t clamped = 0;
    size_t singular = 0;
    size_t not_converged = 0;
    double max_revolute = 0.0;   ///< max |q_c - q_d| over revolute joints, robot angle unit
    double max_prismatic = 0.0;  ///< over prismatic joints, robot length unit
    /// Largest change of q_c - q_d from one row to the next: revolute joints (robot
    /// angle unit), prismatic joints (robot length unit).
    double max_step_revolute = 0.0;
    double max_step_prismatic = 0.0;
    Eigen::VectorXd previous;  ///< q_c - q_d of the last row tallied
};

/// Corrects one nominal target q_d (robot file units) with config: each on its own
/// (rcal_correct_joints), or, tracking, as the next tick of a loop
/// (rcal_correct_joints_tracking: the correction moves from data's previous one by at
/// most config.max_correction_rate x config.period). Throws ComputeError for a status
/// that leaves q_c unwritten (RCAL_E_NONFINITE from an overflow, RCAL_E_ARG,
/// RCAL_E_JOINT_LIMIT: a target beyond the calibration's joint limits).
Compensated compensate(const rcal_calibration_t& record, const Robot& robot, const Eigen::VectorXd& q_d,
                       const rcal_correction_config_t& config, bool tracking, rcal_correction_data_t& data);

/// The same with the defaults, each target on its own (rcal_correct_joints).
Compensated compensate(const rcal_calibration_t& record, const Robot& robot, const Eigen::VectorXd& q_d,
                       rcal_correction_data_t& data);

/// Adds one result to the summary.
void tally(CompensationSummary& summary, const Robot& robot, const Eigen::VectorXd& q_d, const Compensated& c);

/// "converged", "orientation_limited", "clamped", "singular", "not_converged" (the CSV
/// status column).
std::string status_word(rcal_status_t status);

/// `rcal compensate`'s whole table: the targets' q1..qn (robot units) corrected row by
/// row (compensate(); tracking from no correction at the first row when trajectory),
/// as the CORRECTED.csv text (a "# " header line naming robot, cal_file, G and, for a
/// trajectory, rate_hz and the rate limit; then id if the targets have one, q1..qn with
/// 17 digits, status) and the summary. Throws InputError "FILE:LINE: ..." for a
/// missing q column, a cell that is not a number, or a target compensate() refuses.
struct CompensationTable {
    std::string csv;
    CompensationSummary summary;
};
CompensationTable compensate_table(const rcal_calibration_t& record, const Robot& robot, const CsvTable& targets,
                                   const rcal_correction_config_t& config, bool trajectory, double rate_hz,
                                   const std::string& cal_file, int task_dim);

/// The summary lines `rcal compensate` writes to stderr (the counts per status, the
/// largest correction and row-to-row change, and for a trajectory the rate limit).
std::string format_compensation_summary(const CompensationSummary& summary, const Robot& robot, bool trajectory,
                                        double rate_hz, const rcal_correction_config_t& config);

}  // namespace rcal
