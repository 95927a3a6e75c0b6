// Joint compensation on the host (`rcal compensate`): the firmware's own correction
// (rcal_correct_joints, the same C library a controller links) applied to a table of
// nominal joint targets, with the controller's own acceptance check on the
// calibration first.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calibration/calibration_file.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_calibration.h"
#include "rcal/rcal_correction.h"

namespace rcal {

/// The firmware calibration record a controller of robot would install for cal: its
/// chains (already in the robot's frame), task_dim, joint limits, the model hash in two
/// halves, the default per-joint correction bounds. Throws InputError naming cal_file, with the firmware's reason, when
/// rcal_calibration_validate (what rcal_slot_install runs) rejects it against the
/// chain compiled from robot and the default limits.
rcal_calibration_t calibration_record(const Calibration& cal, const Robot& robot, const std::string& cal_file);

/// One corrected target.
struct Compensated {
    Eigen::VectorXd q;                ///< corrected joint command, robot file units
    rcal_status_t status = RCAL_E_ARG;  ///< rcal_correct_joints' status
};

struct CompensationSummary {
    size_t rows = 0;
    size_t converged = 0;
    size_t orientation_limited = 0;
    size_t clamped = 0;
    size_t singular = 0;
    size_t not_converged = 0;
    double max_revolute = 0.0;   ///< max |q_c - q_d| over revolute joints, robot angle unit
    double max_prismatic = 0.0;  ///< over prismatic joints, robot length unit
};

/// Corrects one nominal target q_d (robot file units) with the firmware's default
/// correction settings. Throws ComputeError for a status that leaves q_c unwritten
/// (RCAL_E_NONFINITE from an overflow, RCAL_E_ARG, RCAL_E_JOINT_LIMIT: a target beyond
/// the calibration's joint limits).
Compensated compensate(const rcal_calibration_t& record, const Robot& robot, const Eigen::VectorXd& q_d,
                       rcal_correction_data_t& data);

/// Adds one result to the summary.
void tally(CompensationSummary& summary, const Robot& robot, const Eigen::VectorXd& q_d, const Compensated& c);

/// "converged", "orientation_limited", "clamped", "singular", "not_converged" (the CSV
/// status column).
std::string status_word(rcal_status_t status);

}  // namespace rcal
