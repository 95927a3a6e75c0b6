// A kinematic chain as a product of elementary factors, some of which carry an error
// parameter. Every model of the host (the nominal robot, and each error model of
// Sec. 5-8 of the reference chapter) is one of these; compile() turns it, for given
// parameter values, into the firmware's compiled chain (n+1 constant transforms).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_model.h"

namespace rcal {

/// One elementary factor of the product M = F_1 F_2 ... F_m.
struct Factor {
    enum class Kind : unsigned char {
        Rot,    ///< R(axis, value + delta[param])
        Trans,  ///< T(axis, value + delta[param])
        Joint   ///< joint motion: Rz(q[joint]) for revolute, Tz(q[joint]) for prismatic
    };
    Kind kind = Kind::Rot;
    Axis axis = Axis::Z;
    double value = 0.0;  ///< nominal value [rad or m]
    int param = -1;      ///< index into the parameter-error vector, or -1
    int joint = -1;      ///< joint index (Kind::Joint only)

    static Factor rot(Axis a, double v, int p = -1) { return {Kind::Rot, a, v, p, -1}; }
    static Factor trans(Axis a, double v, int p = -1) { return {Kind::Trans, a, v, p, -1}; }
    static Factor joint_motion(int j) { return {Kind::Joint, Axis::Z, 0.0, -1, j}; }
};

struct Chain {
    std::vector<Factor> factors;
    std::vector<JointType> joint_types;  ///< one per Joint factor, in chain order

    int joint_count() const { return static_cast<int>(joint_types.size()); }
    /// Largest param index + 1 (0 when no factor carries a parameter).
    int param_count() const;

    /// The elementary transform of factor k at joint values q and parameter errors delta
    /// (delta may be empty: all zero).
    Eigen::Isometry3d factor_transform(size_t k, const Eigen::VectorXd& q, const Eigen::VectorXd& delta) const;

    /// Forward kinematics by the plain product of every factor (the host's reference,
    /// independent of the firmware). q in SI; delta empty or param_count() long.
    Eigen::Isometry3d fk(const Eigen::VectorXd& q, const Eigen::VectorXd& delta = Eigen::VectorXd()) const;

    /// Folds the constant factors between joints into the n+1 transforms of the
    /// firmware's compiled chain, for parameter errors delta.
    rcal_model_t compile(const Eigen::VectorXd& delta = Eigen::VectorXd()) const;

    /// At q = 0 and no parameter errors: each joint's frame right before its motion
    /// (z on the joint axis), in the chain's base frame.
    std::vector<Eigen::Isometry3d> joint_frames_at_zero() const;
};

/// The rotation A = Rz(phi) Ry(theta) with A e_z = axis (unit) that nominal_chain puts
/// around a URDF joint's motion: Rot(axis, q) = A Rz(q) A^T. Identity for axis = z.
Eigen::Matrix3d axis_frame(const Eigen::Vector3d& axis);
/// Its two angles.
void axis_frame_angles(const Eigen::Vector3d& axis, double* phi, double* theta);

/// The nominal chain of a robot description: base (xyz then rpy), each joint in its
/// convention (dh: Rz(theta) Tz(d) Tx(a) Rx(alpha), then Ry(beta) where a row has
/// Hayati's beta (Eq. 16); mdh: Rx(alpha) Tx(a) Rz(theta) Tz(d)) with the joint motion on theta (R) or d (P), then the tool. A URDF chain:
/// each joint's origin (xyz, then rpy), then its motion about its axis as
/// A Rz(q) A^T (prismatic: A Tz(q) A^T), A = Rz(phi) Ry(theta) turning z onto the axis,
/// so the frame right before each motion has z on the joint axis; then the fixed
/// transform to tip_link and the tool. No parameters.
Chain nominal_chain(const Robot& robot);

/// Joint readings in the robot file's units to SI, and back.
Eigen::VectorXd joints_to_si(const Robot& robot, const Eigen::VectorXd& q_file);
Eigen::VectorXd joints_from_si(const Robot& robot, const Eigen::VectorXd& q_si);

}  // namespace rcal
