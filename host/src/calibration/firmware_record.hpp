// The one conversion from the host's calibration record (calibration_file.hpp) to the
// firmware's (rcal_calibration_t): what `rcal compensate` corrects with and what
// `rcal publish` checks before it sends, field by field with the same names.
#pragma once

#include "calibration/calibration_file.hpp"
#include "rcal/rcal_calibration.h"

namespace rcal {

/// cal as the firmware record: both chains (already in the robot's frame), task_dim,
/// model_hash, joint_min / joint_max, sequence 0 and
/// the default max_correction of each joint type (rcal_calibration_init). Not
/// validated: rcal_calibration_validate does that.
rcal_calibration_t firmware_record(const Calibration& cal);

}  // namespace rcal
