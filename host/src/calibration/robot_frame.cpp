#include "calibration/robot_frame.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "model/geometry.hpp"

namespace rcal {

namespace {

// S_i for one joint: the motion of frame W (world_T_frame of chain, axis z) that
// commutes with the joint's motion and brings it closest to the reference frame Wr.
Eigen::Isometry3d gauge(const Eigen::Isometry3d& W, const Eigen::Isometry3d& Wr, const uint8_t type)
{
    const Eigen::Matrix3d D = W.linear().transpose() * Wr.linear();
    // argmax_a tr(Wr^T W Rz(a)) = cos a (D00 + D11) + sin a (D10 - D01) + D22.
    const double a = std::atan2(D(1, 0) - D(0, 1), D(0, 0) + D(1, 1));
    const Eigen::Vector3d to_ref = W.linear().transpose() * (Wr.translation() - W.translation());
    Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
    S.linear() = rot(Axis::Z, a);
    if (type == RCAL_JOINT_PRISMATIC) {
        S.translation() = to_ref;  // any shift commutes with Tz(q)
    } else {
        S.translation() = Eigen::Vector3d(0.0, 0.0, to_ref.z());  // along the axis only
    }
    return S;
}

}  // namespace

rcal_model_t in_link_frames_of(const rcal_model_t& chain, const rcal_model_t& reference)
{
    rcal_model_t out = chain;
    const uint32_t n = chain.joint_count;
    Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d Wr = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d S_prev = Eigen::Isometry3d::Identity();
    for (uint32_t i = 0; i < n; ++i) {
        // Frame before joint i+1's motion at q = 0 (every M_j(0) is the identity).
        const Eigen::Isometry3d L = from_firmware(chain.link[i]);
        W = W * L;
        Wr = Wr * from_firmware(reference.link[i]);
        const Eigen::Isometry3d S = gauge(W, Wr, chain.joint_type[i]);
        if (!S.isApprox(Eigen::Isometry3d::Identity(), 0.0) || !S_prev.isApprox(Eigen::Isometry3d::Identity(), 0.0)) {
            out.link[i] = to_firmware(S_prev.inverse() * L * S);
        }
        S_prev = S;
    }
    if (!S_prev.isApprox(Eigen::Isometry3d::Identity(), 0.0)) {
        out.link[n] = to_firmware(S_prev.inverse() * from_firmware(chain.link[n]));
    }
    return out;
}

RobotFrameChain to_robot_frame(const rcal_model_t& calibrated, const rcal_model_t& fitted_nominal,
                               const rcal_model_t& robot_nominal, const bool registered)
{
    RobotFrameChain r;
    r.registration = to_firmware(Eigen::Isometry3d::Identity());
    if (!registered) {
        r.calibrated = in_link_frames_of(calibrated, robot_nominal);
        return r;
    }
    r.calibrated = in_link_frames_of(calibrated, fitted_nominal);
    const Eigen::Isometry3d measured_link0 = from_firmware(r.calibrated.link[0]);
    r.registration = to_firmware(measured_link0 * from_firmware(robot_nominal.link[0]).inverse());
    r.calibrated.link[0] = robot_nominal.link[0];
    return r;
}

}  // namespace rcal
