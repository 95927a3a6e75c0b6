// Closed-form rigid registration of point sets (Horn 1987; Kabsch 1976, via the SVD
// with the reflection fix), used to place a measurement frame given only roughly, or
// as `base: auto`, before a fit: the nominal tool points are registered onto the
// measured ones.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dataset.hpp"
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

}  // namespace rcal
