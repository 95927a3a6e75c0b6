// The calibration file (YAML) that `rcal fit` and `rcal simulate --truth-out` write and
// `eval`, `compensate` and `publish` read. It carries the identified parameters (for
// people: robot units, with their standard deviations) and the nominal and calibrated
// compiled chains (for machines: SI, full precision), which is all a controller needs.
#pragma once

#include <cstdint>
#include <optional>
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
    static constexpr int kFormat = 1;
    std::string robot;              ///< robot name
    std::uint64_t model_hash = 0;   ///< model_hash() of the robot description it was made for
    std::string joints;             ///< "RRPRRR"
    int G = 6;                      ///< measured task coordinates (3, 5, 6)
    std::string approach;           ///< "edh", "inc", "modinc"
    std::string solver;             ///< "ipopt", "linear", "amoeba", "kalman", or "simulate" for a truth file
    std::string created;            ///< UTC time of the fit, ISO 8601
    std::string length_unit = "mm"; ///< units of the parameter values
    std::string angle_unit = "deg";
    std::vector<CalibrationParameter> parameters;
    rcal_model_t nominal{};         ///< compiled nominal chain (SI)
    rcal_model_t calibrated{};      ///< compiled calibrated chain (SI)
    /// link[0] of the robot description's own nominal chain, when the fit registered
    /// the measurement frame (base: auto, or a rough base): nominal and calibrated are
    /// then in that registered frame, and nominal.link[0] differs from this. The
    /// optional key chain.robot_link0 of format 1: absent without a registration and in
    /// older files, which load as before.
    std::optional<rcal_transform_t> robot_link0;
};

/// The file's text. Numbers of the chains are written with 17 significant digits, so
/// reading gives back the same doubles.
std::string format_calibration(const Calibration& cal);

/// Writes the file whole or not at all (temporary file, then rename).
void save_calibration(const std::string& path, const Calibration& cal);

/// Reads and validates a calibration file: every key known and present, numbers
/// finite, joint count 1..8 and matching the chains, both chains passing
/// rcal_model_validate. Throws InputError "FILE:LINE: what" otherwise.
Calibration load_calibration(const std::string& path);
Calibration parse_calibration(const std::string& text, const std::string& file);

/// Throws InputError unless cal was made for this robot description (same model hash
/// and joint types), naming both robots.
void check_calibration_matches(const Calibration& cal, const Robot& robot, const std::string& cal_file);

/// cal re-expressed in the robot's own frame, the one its controller's nominal
/// kinematics works in, for a calibration fitted in a registered measurement frame:
/// link[0] of both chains becomes robot_link0 (the robot's own nominal link 0), the
/// other links stay. A fit in a registered frame cannot see link 0 (it is a rigid
/// motion of the whole arm, like the frame), so the calibrated frame 0 is taken where
/// the nominal one is. Bit for bit cal (robot_link0 cleared) when cal.nominal.link[0]
/// already equals robot_link0 (no registration: link 0's errors were seen and stay).
/// The result's robot_link0 is empty. Compensation and publishing use it; evaluation
/// on measured data keeps the measurement frame.
Calibration in_robot_frame(const Calibration& cal, const rcal_transform_t& robot_link0);
/// The same with cal.robot_link0 (cal unchanged when it has none).
Calibration in_robot_frame(const Calibration& cal);

/// The part of a calibration that comes from the robot it is made for: name, model
/// hash, joint types, G, units, created = now, solver as given, and the robot's
/// compiled nominal chain as both chains (no parameters, approach empty). Fits and
/// simulations fill in the rest.
Calibration calibration_for(const Robot& robot, const std::string& solver);

/// The current time as ISO 8601 UTC ("2026-12-13T09:00:00Z").
std::string utc_now();

}  // namespace rcal
