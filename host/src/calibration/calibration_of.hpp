// Where a fit ends: the calibration record of one estimator's run.
#pragma once

#include <cstddef>
#include <string>

#include "calibration/calibration_file.hpp"
#include "fit/fit_report.hpp"
#include "fit/identify.hpp"
#include "model/robot.hpp"

namespace rcal {

/// The calibration file of run r: the estimated parameters in the robot file's units
/// with their std, the described robot's nominal chain, the calibrated chain in the
/// robot's frame and the nominal link frames, and the registration the fit found
/// (to_robot_frame). described: the robot description as the user gave it (its hash,
/// its nominal chain: the controller's).
Calibration calibration_of(const Identification& id, const Robot& described, size_t r = 0);

/// `rcal fit --truth FILE` (simulated data): the true parameters of a calibration file
/// by name, in the robot file's units. Throws what check_calibration_matches throws
/// for a file of another robot, and UsageError when the file holds another approach's
/// parameters than approach (naming the --approach to fit with).
Truth load_truth(const std::string& file, const Robot& robot, Approach approach);

}  // namespace rcal
