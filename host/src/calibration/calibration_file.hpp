// The calibration file (YAML) that `rcal fit` and `rcal simulate --truth-out` write and
// `eval`, `compensate` and `publish` read. It carries the identified parameters (for
// people: robot units, with their standard deviations) and the calibration record a
// controller runs (for machines: SI, full precision, the names of rcal_calibration_t):
// the nominal and calibrated compiled chains in the robot's own frame, task_dim and
// the joint limits; and, separately, the registration (measurement frame <- robot
// frame) that evaluation on measured data applies.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/robot.hpp"
#include "rcal/rcal_model.h"

namespace rcal {

struct CalibrationParameter {
    std::string name;   ///< e.g. "dq2" (error-model notation)
    std::string kind;   ///< "rotation" or "translation"
    double value = 0;   ///< identified error, in `unit`
    double std = 0;     ///< its standard deviation, in `unit`: 0 for a truth file, NaN when the data
                        ///< could not give it (written `.nan`)
    std::string unit;   ///< the robot file's "mm"/"m" or "deg"/"rad"
};

struct Calibration {
    static constexpr int kFormat = 2;
    std::string robot;              ///< robot name
    std::uint64_t model_hash = 0;   ///< model_hash() of the robot description it was made for
    std::string joints;             ///< "RRPRRR"
    int task_dim = 6;               ///< G, the measured task coordinates (3, 5, 6)
    std::string approach;           ///< "edh", "inc", "modinc"
    std::string solver;             ///< "ipopt", "linear", "amoeba", "kalman", or "simulate" for a truth file
    std::string created;            ///< UTC time of the fit, ISO 8601
    std::string length_unit = "mm"; ///< units of the parameter values
    std::string angle_unit = "deg";
    std::vector<CalibrationParameter> parameters;
    /// The robot's own compiled nominal chain: the controller's, in the robot's frame.
    rcal_model_t nominal{};
    /// The identified chain in the robot's frame and in nominal's link frames
    /// (robot_frame.hpp), whatever the error model: what the install limits compare.
    rcal_model_t calibrated{};
    /// The robot's joint limits [rad revolute, m prismatic], one per joint, from the
    /// robot description: a corrected command stays within them.
    std::vector<double> joint_min, joint_max;
    /// Measurement frame <- robot frame: the identity unless the fit registered the
    /// measurement frame (base: auto, or a rough base). measurement_chain() applies it.
    rcal_transform_t registration{{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}};
};

/// The file's text. Numbers of the chains are written with 17 significant digits, so
/// reading gives back the same doubles.
std::string format_calibration(const Calibration& cal);

/// Writes the file whole or not at all (temporary file, then rename).
void save_calibration(const std::string& path, const Calibration& cal);

/// Reads and validates a calibration file: every key known and present, numbers
/// finite, joint count 1..8 and matching the chains and limits, both chains and the
/// registration passing rcal_model_validate, joint_min < joint_max. Throws InputError
/// "FILE:LINE: what" otherwise; a file of format 1 (rcal before the robot-frame record:
/// its chains may be in the measurement frame, and it has no joint limits) is refused
/// with a message naming the file and the format: fit again.
Calibration load_calibration(const std::string& path);
Calibration parse_calibration(const std::string& text, const std::string& file);

/// Throws InputError unless cal was made for this robot description (same model hash
/// and joint types), naming both robots.
void check_calibration_matches(const Calibration& cal, const Robot& robot, const std::string& cal_file);

/// The calibrated chain in the measurement frame: link 0 is registration * link 0.
/// What predictions of measured data use (rcal eval, rcal simulate --truth-in).
rcal_model_t measurement_chain(const Calibration& cal);

/// The part of a calibration that comes from the robot it is made for: name, model
/// hash, joint types, task_dim = G, units, joint limits, created = now, solver as
/// given, the robot's compiled nominal chain as both chains and the identity
/// registration (no parameters, approach empty). Fits and simulations fill in the rest.
Calibration calibration_for(const Robot& robot, const std::string& solver);

/// The current time as ISO 8601 UTC ("2026-12-13T09:00:00Z").
std::string utc_now();

}  // namespace rcal
