// Closed-form rigid registration of point sets (Horn 1987; Kabsch 1976, via the SVD
// with the reflection fix), used to place a measurement frame given only roughly, or
// as `base: auto`, before a fit: the nominal tool points are registered onto the
// measured ones.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "data/dataset.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_model.h"

namespace rcal {

struct RigidRegistration {
    Eigen::Isometry3d to_T_from = Eigen::Isometry3d::Identity();  ///< maps `from` points onto `to` points
    double rms = 0.0;  ///< root mean square of |to_T_from * from_i - to_i|, in the points' unit
    double max = 0.0;  ///< largest of those distances
};

/// The proper rigid transform T (rotation, det +1, and translation; no scale)
/// minimising sum_i |T from_i - to_i|^2, for 3 x k point sets with k >= 3.
/// Throws ComputeError when k < 3, the sizes differ, a point is not finite, or the
/// `from` points lie (nearly) on one line, so that a rotation about it is undetermined.
/// O(k), no iteration.
RigidRegistration register_points(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to);

/// Registers the measurement frame of a compiled chain on measured tool points: the
/// rigid C with measured p_i ~ C * predicted p_i over the given poses (every pose when
/// empty), predictions by the firmware FK of model. Returns model with link[0]
/// replaced by C * link[0]; writes the registration to *registration if not null.
/// Throws ComputeError as register_points does.
rcal_model_t register_base(const rcal_model_t& model, const Dataset& data, const std::vector<size_t>& poses,
                           RigidRegistration* registration = nullptr);

/// Above this mean position error of the nominal chain on the calibration poses [m],
/// a fit registers the measurement frame first even when the description gives one:
/// base errors this large are beyond the small-error linearity the error parameters
/// are meant for (and beyond their default bounds).
constexpr double kRegisterAboveMeanError = 20e-3;

/// What register_robot_base did.
struct BaseRegistration {
    bool registered = false;
    std::string reason;              ///< "base: auto", or "nominal mean error 153.2 mm > 20 mm"; "" if not registered
    double nominal_mean = 0.0;       ///< mean position error of the description's nominal chain on the poses [m]; NaN for base: auto
    RigidRegistration registration;  ///< the closed-form fit (to_T_from: described measurement frame to registered)
};

/// The robot a fit works with: robot itself, or, when robot.base_auto or the nominal
/// mean position error over poses (every pose when empty) exceeds threshold [m],
/// robot with world_T_base replaced by the measurement frame registered on the tool
/// points (Horn/Kabsch, register_base) and base_auto false. Writes what it did to *out
/// if not null. Throws ComputeError as register_points does.
Robot register_robot_base(const Robot& robot, const Dataset& data, const std::vector<size_t>& poses, double threshold,
                          BaseRegistration* out = nullptr);

/// `rcal eval ROBOT nominal DATA`: the robot's compiled nominal chain; with base: auto
/// its measurement frame registered first on the data's tool points (the cal rows
/// when the data has a set column; register_base), and *note (if not null) the line
/// that says so (the frame found, on how many points, the rms); "" without base: auto.
rcal_model_t nominal_in_measurement_frame(const Robot& robot, const Dataset& data, std::string* note);

}  // namespace rcal
