// `rcal simulate`'s true robot as a calibration record: drawn from an error model's
// parameters, or read from a calibration file. Apart from calibration_of, so that a
// program without the estimators (rcal itself) links it without them.
#pragma once

#include <cstdint>
#include <string>

#include "calibration/calibration_file.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_model.h"

namespace rcal {

/// `rcal simulate`'s true robot: its calibration file (solver "simulate", std 0), its
/// compiled chain in the measurement frame (what simulate_poses measures), and the
/// data file's comment line that says what it is.
struct SimulatedTruth {
    Calibration calibration;
    rcal_model_t chain{};
    std::string what;
};

/// The true robot drawn from approach's error model: every parameter error from
/// N(0, error_length) (translations) or N(0, error_angle) (rotations) [SI], drawn by
/// random_errors with Rng(error_seed(seed)); the file's parameters in robot units, its
/// calibrated chain in the nominal link frames.
SimulatedTruth draw_truth(const Robot& robot, Approach approach, double error_length, double error_angle,
                          std::uint64_t seed);

/// The true robot of a calibration file (its calibrated chain and registration).
/// Throws what load_calibration and check_calibration_matches throw.
SimulatedTruth truth_from_file(const Robot& robot, const std::string& file);

}  // namespace rcal
