// The tests' own forward kinematics, written apart from the firmware (firmware/src)
// and the host's models so that an error in either cannot cancel in a test: plain
// double 4x4 homogeneous matrices multiplied out, for
//   - a compiled chain (rcal_model_t, read as data): link[0] M_1(q_1) link[1] ... link[n],
//     M_i = Rz(q_i) for a revolute joint, Tz(q_i) for a prismatic one;
//   - a D&H description (the robot YAML's numbers): base A_1(q_1) ... A_n(q_n) tool with
//     A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) Ry(beta_i) (dh; beta_i = 0 where the
//     row has none) or Rx(alpha_i) Tx(a_i) Rz(theta_i) Tz(d_i) (mdh), theta_i = q_i +
//     theta (R) or d_i = q_i + d (P).
// reference_poses() makes simulated measurements with this FK, drawing the same
// random numbers in the same order as rcal::simulate_poses (data/simulate.hpp), so a
// test can both fit data whose truth it computed itself and check the simulator
// against it. Include before rcal_test.h.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "data/dataset.hpp"
#include "data/simulate.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_model.h"
#include "util/random.hpp"

namespace rcal_test {

/// A homogeneous transform as a plain row-major 4x4 matrix.
struct Mat4 {
    double m[4][4];

    static Mat4 identity()
    {
        Mat4 t{};
        for (int i = 0; i < 4; ++i) {
            t.m[i][i] = 1.0;
        }
        return t;
    }

    Mat4 operator*(const Mat4& b) const
    {
        Mat4 c{};
        for (int i = 0; i < 4; ++i) {
            for (int j = 0; j < 4; ++j) {
                double s = 0.0;
                for (int k = 0; k < 4; ++k) {
                    s += m[i][k] * b.m[k][j];
                }
                c.m[i][j] = s;
            }
        }
        return c;
    }

    Eigen::Vector3d position() const { return Eigen::Vector3d(m[0][3], m[1][3], m[2][3]); }

    Eigen::Matrix3d rotation() const
    {
        Eigen::Matrix3d R;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                R(i, j) = m[i][j];
            }
        }
        return R;
    }
};

/// Rotation by a about the axis 0 (x), 1 (y) or 2 (z).
inline Mat4 ref_rot(const int axis, const double a)
{
    const int i = (axis + 1) % 3;  // the plane (i, j) turns: y-z about x, z-x about y, x-y about z
    const int j = (axis + 2) % 3;
    Mat4 t = Mat4::identity();
    t.m[i][i] = std::cos(a);
    t.m[i][j] = -std::sin(a);
    t.m[j][i] = std::sin(a);
    t.m[j][j] = std::cos(a);
    return t;
}

inline Mat4 ref_rot_x(const double a) { return ref_rot(0, a); }
inline Mat4 ref_rot_y(const double a) { return ref_rot(1, a); }
inline Mat4 ref_rot_z(const double a) { return ref_rot(2, a); }

inline Mat4 ref_trans(const double x, const double y, const double z)
{
    Mat4 t = Mat4::identity();
    t.m[0][3] = x;
    t.m[1][3] = y;
    t.m[2][3] = z;
    return t;
}

/// xyz + fixed-axis roll, pitch, yaw (the robot YAML's `rpy`): T(xyz) Rz(y) Ry(p) Rx(r).
inline Mat4 ref_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy)
{
    return ref_trans(xyz[0], xyz[1], xyz[2]) * ref_rot_z(rpy[2]) * ref_rot_y(rpy[1]) * ref_rot_x(rpy[0]);
}

/// A rigid transform of the compiled chain, read as numbers (R row-major, p).
inline Mat4 ref_of(const rcal_transform_t& t)
{
    Mat4 out = Mat4::identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            out.m[i][j] = static_cast<double>(t.R[3 * i + j]);
        }
        out.m[i][3] = static_cast<double>(t.p[i]);
    }
    return out;
}

/// An Eigen transform (a robot description's base or tool) as a Mat4.
inline Mat4 ref_of(const Eigen::Isometry3d& T)
{
    Mat4 out = Mat4::identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 4; ++j) {
            out.m[i][j] = T.matrix()(i, j);
        }
    }
    return out;
}

/// World_T_tool of a compiled chain at joint values q [rad | m].
inline Mat4 chain_fk(const rcal_model_t& chain, const Eigen::VectorXd& q)
{
    Mat4 T = ref_of(chain.link[0]);
    for (std::size_t i = 0; i < chain.joint_count; ++i) {
        const double v = q[static_cast<Eigen::Index>(i)];
        T = T * (chain.joint_type[i] == RCAL_JOINT_PRISMATIC ? ref_trans(0, 0, v) : ref_rot_z(v)) *
            ref_of(chain.link[i + 1]);
    }
    return T;
}

/// A Mat4 as an Eigen transform, to compare with the host's poses.
inline Eigen::Isometry3d isometry_of(const Mat4& t)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 4; ++j) {
            T.matrix()(i, j) = t.m[i][j];
        }
    }
    return T;
}

/// chain_fk as an Eigen transform.
inline Eigen::Isometry3d chain_pose(const rcal_model_t& chain, const Eigen::VectorXd& q)
{
    return isometry_of(chain_fk(chain, q));
}

/// One joint of a D&H table in SI (rad, m).
struct DhJoint {
    bool prismatic = false;
    double theta = 0.0, d = 0.0, a = 0.0, alpha = 0.0, beta = 0.0;
};

/// A robot as its D&H numbers: what a robot YAML says, in SI.
struct DhRobot {
    bool modified = false;  ///< mdh (Craig) instead of standard dh
    Mat4 base = Mat4::identity();
    std::vector<DhJoint> joints;
    Mat4 tool = Mat4::identity();
};

/// The numbers of a loaded robot description (no model code involved: the YAML's
/// values as the reader stored them, SI). D&H descriptions only (dh or mdh): a URDF
/// robot's joints carry no D&H numbers, and this aborts.
inline DhRobot dh_of(const rcal::Robot& r)
{
    if (r.convention == rcal::Convention::URDF) {
        std::fprintf(stderr, "rcal_test::dh_of: %s is a URDF robot, not a D&H table\n", r.name.c_str());
        std::abort();
    }
    DhRobot out;
    out.modified = r.convention == rcal::Convention::MDH;
    out.base = ref_of(r.world_T_base);
    out.tool = ref_of(r.flange_T_tool);
    for (const rcal::JointDesc& j : r.joints) {
        out.joints.push_back({j.type == rcal::JointType::Prismatic, j.theta, j.d, j.a, j.alpha, j.beta});
    }
    return out;
}

/// World_T_tool of a D&H robot at joint values q [rad | m].
inline Mat4 dh_fk(const DhRobot& r, const Eigen::VectorXd& q)
{
    Mat4 T = r.base;
    for (std::size_t i = 0; i < r.joints.size(); ++i) {
        const DhJoint& j = r.joints[i];
        const double v = q[static_cast<Eigen::Index>(i)];
        const double theta = j.prismatic ? j.theta : j.theta + v;
        const double d = j.prismatic ? j.d + v : j.d;
        T = T * (r.modified ? ref_rot_x(j.alpha) * ref_trans(j.a, 0, 0) * ref_rot_z(theta) * ref_trans(0, 0, d)
                            : ref_rot_z(theta) * ref_trans(0, 0, d) * ref_trans(j.a, 0, 0) * ref_rot_x(j.alpha) *
                                  ref_rot_y(j.beta));
    }
    return T * r.tool;
}

/// The exponential of a rotation vector (Rodrigues' formula), for the angle noise.
inline Eigen::Matrix3d ref_rotation_exp(const Eigen::Vector3d& w)
{
    const double th = w.norm();
    if (th < 1e-300) {
        return Eigen::Matrix3d::Identity();
    }
    const Eigen::Vector3d k = w / th;
    Eigen::Matrix3d K;
    K << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
    return Eigen::Matrix3d::Identity() + std::sin(th) * K + (1.0 - std::cos(th)) * K * K;
}

/// Simulated measurements of the true robot `fk` (joint values -> world_T_tool), with
/// robot's joint count, types, limits and G, drawn as rcal::simulate_poses draws
/// them: per pose from Rng(options.seed) the joints uniform within the limits, their
/// noise, the position noise, the angle noise. ids "1".."K".
inline rcal::Dataset reference_poses(const rcal::Robot& robot, const std::function<Mat4(const Eigen::VectorXd&)>& fk,
                                     const rcal::SimulationOptions& options)
{
    const int n = robot.joint_count();
    rcal::Dataset d;
    d.G = robot.G();
    d.joint_count = n;
    d.has_id = true;
    d.poses.resize(static_cast<std::size_t>(options.poses));
    rcal::Rng rng(options.seed);
    for (int k = 0; k < options.poses; ++k) {
        rcal::Pose& p = d.poses[static_cast<std::size_t>(k)];
        Eigen::VectorXd q(n);
        for (int i = 0; i < n; ++i) {
            const rcal::JointDesc& j = robot.joints[static_cast<std::size_t>(i)];
            q[i] = j.lower + (j.upper - j.lower) * rng.uniform();
        }
        p.q.resize(n);
        for (int i = 0; i < n; ++i) {
            const bool revolute = robot.joints[static_cast<std::size_t>(i)].type == rcal::JointType::Revolute;
            p.q[i] = q[i] + (revolute ? options.noise_joint : options.noise_joint_length) * rng.normal();
        }
        const Mat4 T = fk(q);
        const Eigen::Matrix3d R = T.rotation();
        p.position = T.position();
        for (int i = 0; i < 3; ++i) {
            p.position[i] += options.noise_position * rng.normal();
        }
        if (d.G == 5) {
            const double a = options.noise_angle * rng.normal();
            const double b = options.noise_angle * rng.normal();
            p.axis = (ref_rotation_exp(a * R.col(0) + b * R.col(1)) * R.col(2)).normalized();
            p.rotation = rcal::rotation_with_z(p.axis);
        } else if (d.G == 6) {
            Eigen::Vector3d w;
            for (int i = 0; i < 3; ++i) {
                w[i] = options.noise_angle * rng.normal();
            }
            p.rotation = ref_rotation_exp(w) * R;
            p.axis = p.rotation.col(2);
        }
        p.id = std::to_string(k + 1);
        p.line = k + 1;
    }
    return d;
}

/// One measurement of the true chain at joints q (exact joints): this FK plus noise,
/// sigma_position [m] per coordinate of the point, the orientation turned by
/// sigma_angle [rad] about each world axis (its z column the tool axis).
inline rcal::Pose measured_pose(const rcal_model_t& truth, const Eigen::VectorXd& q, const double sigma_position,
                                const double sigma_angle, rcal::Rng& rng)
{
    const Mat4 T = chain_fk(truth, q);
    rcal::Pose p;
    p.q = q;
    p.position = T.position();
    for (int i = 0; i < 3; ++i) {
        p.position[i] += sigma_position * rng.normal();
    }
    const Eigen::Vector3d w(sigma_angle * rng.normal(), sigma_angle * rng.normal(), sigma_angle * rng.normal());
    p.rotation = ref_rotation_exp(w) * T.rotation();
    p.axis = p.rotation.col(2);
    return p;
}

/// reference_poses of a compiled true chain.
inline rcal::Dataset reference_poses(const rcal::Robot& robot, const rcal_model_t& truth,
                                     const rcal::SimulationOptions& options)
{
    return reference_poses(
        robot, [&truth](const Eigen::VectorXd& q) { return chain_fk(truth, q); }, options);
}

/// Mean |measured - fk(recorded joints)| position error [mm] of the poses `rows` (all
/// when empty): the floor a perfect calibration of the robot `fk` reaches on data.
inline double reference_mean_mm(const std::function<Mat4(const Eigen::VectorXd&)>& fk, const rcal::Dataset& data,
                                const std::vector<std::size_t>& rows = {})
{
    double sum = 0.0;
    const std::size_t count = rows.empty() ? data.poses.size() : rows.size();
    for (std::size_t k = 0; k < count; ++k) {
        const rcal::Pose& p = data.poses[rows.empty() ? k : rows[k]];
        sum += (fk(p.q).position() - p.position).norm();
    }
    return 1e3 * sum / static_cast<double>(count);
}

inline double reference_mean_mm(const rcal_model_t& chain, const rcal::Dataset& data,
                                const std::vector<std::size_t>& rows = {})
{
    return reference_mean_mm([&chain](const Eigen::VectorXd& q) { return chain_fk(chain, q); }, data, rows);
}

}  // namespace rcal_test
