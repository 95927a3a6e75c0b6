// Rigid-body helpers on Eigen types, and conversion to/from the firmware's transform.
#pragma once

#include <Eigen/Geometry>

#include "rcal/rcal_model.h"
#include "util/format.hpp"

namespace rcal {

enum class Axis : unsigned char { X = 0, Y = 1, Z = 2 };

/// Elementary rotation about a coordinate axis [rad].
Eigen::Matrix3d rot(Axis axis, double angle);
/// Elementary homogeneous transforms.
Eigen::Isometry3d rot_t(Axis axis, double angle);
Eigen::Isometry3d trans_t(Axis axis, double length);

/// Fixed-axis roll, pitch, yaw [rad]: R = Rz(yaw) Ry(pitch) Rx(roll) (INTERFACE §1).
Eigen::Matrix3d rpy_to_matrix(const Eigen::Vector3d& rpy);
/// Inverse of rpy_to_matrix; pitch in [-pi/2, pi/2].
Eigen::Vector3d matrix_to_rpy(const Eigen::Matrix3d& R);

/// Rotation vector (axis * angle) of R, and its inverse.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R);
Eigen::Matrix3d rotation_exp(const Eigen::Vector3d& w);

/// Conversions to the firmware's row-major transform (rounded to rcal_real_t).
rcal_transform_t to_firmware(const Eigen::Isometry3d& T);
Eigen::Isometry3d from_firmware(const rcal_transform_t& t);

}  // namespace rcal
