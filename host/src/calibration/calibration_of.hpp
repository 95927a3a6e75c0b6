// Where a fit ends: the calibration record of one estimator's run.
#pragma once

#include <cstddef>

#include "calibration/calibration_file.hpp"
#include "fit/identify.hpp"
#include "model/robot.hpp"

namespace rcal {

/// The calibration file of run r: the estimated parameters in the robot file's units
/// with their std, the described robot's nominal chain, the calibrated chain in the
/// robot's frame and the nominal link frames, and the registration the fit found
/// (to_robot_frame). described: the robot description as the user gave it (its hash,
/// its nominal chain: the controller's).
Calibration calibration_of(const Identification& id, const Robot& described, size_t r = 0);

}  // namespace rcal
