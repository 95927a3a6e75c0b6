// Synthetic measurements with known truth (`rcal simulate`, the tests and the
// benchmarks): a "true" robot, configurations uniform within the joint limits, encoder
// and measurement noise. Every draw comes from rcal's own generator (random.hpp), so
// a seed gives the same numbers on every machine.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "data/dataset.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_model.h"
#include "util/random.hpp"

namespace rcal {

/// Noise and size of a simulated data set [SI]; each noise is one standard deviation.
struct SimulationOptions {
    int poses = 0;
    double noise_joint = 0.0;         ///< added to each recorded revolute joint [rad]
    double noise_joint_length = 0.0;  ///< added to each recorded prismatic joint [m]
    double noise_position = 0.0;      ///< added to each measured coordinate of the tool point [m]
    /// Measured tool axis (G = 5) turned by N(0, noise_angle) about each of the two
    /// axes perpendicular to it; measured orientation (G = 6) turned by N(0, noise_angle)
    /// about each world axis [rad].
    double noise_angle = 0.0;
    std::uint64_t seed = 1;

    /// Checks the numbers (poses >= 1, noises finite and >= 0); false with the reason.
    bool validate(std::string* why) const;
};

/// The defaults of `rcal simulate`, in its options' units (its --help prints these):
/// the true robot's error sizes and the measurement noise of a tracker-like device.
struct SimulateDefaults {
    static constexpr double error_length_mm = 0.5;
    static constexpr double error_angle_deg = 0.05;
    static constexpr double noise_position_mm = 0.05;
    static constexpr double noise_angle_deg = 0.01;
    static constexpr double noise_joint_deg = 0.0;
    static constexpr double noise_joint_length_mm = 0.0;
    static constexpr long seed = 1;
    static constexpr Approach approach = Approach::ModInc;  ///< the true robot's error model
};

/// Parameter errors for model, drawn in parameter order: translations ~ N(0,
/// error_length), rotations ~ N(0, error_angle) [SI].
Eigen::VectorXd random_errors(const ErrorModel& model, double error_length, double error_angle, Rng& rng);

/// options.poses poses of the true chain `truth` (compiled, SI) of robot: per pose, in
/// this order from Rng(options.seed): the joints uniform within robot's limits, their
/// noise, the position noise, the angle noise. Recorded joints = true + noise; measured
/// pose = the firmware FK of truth at the true joints, plus noise, with the columns
/// robot.G() asks for. ids "1".."K", no set column. Throws ComputeError if options do
/// not validate or the truth does not fit the robot.
Dataset simulate_poses(const Robot& robot, const rcal_model_t& truth, const SimulationOptions& options);

/// The seed of the parameter errors derived from a simulation seed, so that the poses
/// (Rng(seed)) do not depend on whether errors are drawn.
std::uint64_t error_seed(std::uint64_t seed);

}  // namespace rcal
