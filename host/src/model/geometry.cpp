#include "model/geometry.hpp"

#include <cmath>

namespace rcal {

Eigen::Matrix3d rot(const Axis axis, const double angle)
{
    const Eigen::Vector3d u = Eigen::Vector3d::Unit(static_cast<Eigen::Index>(axis));
    return Eigen::AngleAxisd(angle, u).toRotationMatrix();
}

Eigen::Isometry3d rot_t(const Axis axis, const double angle)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rot(axis, angle);
    return T;
}

Eigen::Isometry3d trans_t(const Axis axis, const double length)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation()[static_cast<Eigen::Index>(axis)] = length;
    return T;
}

Eigen::Matrix3d rpy_to_matrix(const Eigen::Vector3d& rpy)
{
    return rot(Axis::Z, rpy[2]) * rot(Axis::Y, rpy[1]) * rot(Axis::X, rpy[0]);
}

Eigen::Vector3d matrix_to_rpy(const Eigen::Matrix3d& R)
{
    const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
    if (std::abs(std::cos(pitch)) < 1e-12) {
        // Gimbal lock: only yaw -/+ roll is defined; put it all in roll.
        const double roll = std::atan2(pitch > 0 ? R(0, 1) : -R(0, 1), R(1, 1));
        return {roll, pitch, 0.0};
    }
    return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R)
{
    const Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}

Eigen::Matrix3d rotation_exp(const Eigen::Vector3d& w)
{
    const double th = w.norm();
    if (th < 1e-300) {
        return Eigen::Matrix3d::Identity();
    }
    return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

rcal_transform_t to_firmware(const Eigen::Isometry3d& T)
{
    rcal_transform_t t;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            t.R[3 * r + c] = static_cast<rcal_real_t>(T.linear()(r, c));
        }
        t.p[r] = static_cast<rcal_real_t>(T.translation()[r]);
    }
    return t;
}

Eigen::Isometry3d from_firmware(const rcal_transform_t& t)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            T.linear()(r, c) = static_cast<double>(t.R[3 * r + c]);
        }
        T.translation()[r] = static_cast<double>(t.p[r]);
    }
    return T;
}

}  // namespace rcal
