#include "model/chain.hpp"

#include <algorithm>
#include <cmath>

namespace rcal {

int Chain::param_count() const
{
    int n = 0;
    for (const auto& f : factors) {
        n = std::max(n, f.param + 1);
    }
    return n;
}

Eigen::Isometry3d Chain::factor_transform(const size_t k, const Eigen::VectorXd& q, const Eigen::VectorXd& delta) const
{
    const Factor& f = factors[k];
    if (f.kind == Factor::Kind::Joint) {
        const double v = q[f.joint];
        return joint_types[static_cast<size_t>(f.joint)] == JointType::Revolute ? rot_t(Axis::Z, v)
                                                                                 : trans_t(Axis::Z, v);
    }
    const double v = f.value + ((f.param >= 0 && delta.size() > 0) ? delta[f.param] : 0.0);
    return f.kind == Factor::Kind::Rot ? rot_t(f.axis, v) : trans_t(f.axis, v);
}

Eigen::Isometry3d Chain::fk(const Eigen::VectorXd& q, const Eigen::VectorXd& delta) const
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (size_t k = 0; k < factors.size(); ++k) {
        T = T * factor_transform(k, q, delta);
    }
    return T;
}

rcal_model_t Chain::compile(const Eigen::VectorXd& delta) const
{
    rcal_model_t m{};
    m.joint_count = static_cast<uint32_t>(joint_types.size());
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(joint_count());
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    size_t link = 0;
    for (size_t k = 0; k < factors.size(); ++k) {
        if (factors[k].kind == Factor::Kind::Joint) {
            m.link[link] = to_firmware(T);
            m.joint_type[link] = joint_types[link] == JointType::Revolute ? RCAL_JOINT_REVOLUTE : RCAL_JOINT_PRISMATIC;
            ++link;
            T = Eigen::Isometry3d::Identity();
        } else {
            T = T * factor_transform(k, q0, delta);
        }
    }
    m.link[link] = to_firmware(T);
    return m;
}

std::vector<Eigen::Isometry3d> Chain::joint_frames_at_zero() const
{
    std::vector<Eigen::Isometry3d> out;
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(joint_count());
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (size_t k = 0; k < factors.size(); ++k) {
        if (factors[k].kind == Factor::Kind::Joint) {
            out.push_back(T);
        }
        T = T * factor_transform(k, q0, Eigen::VectorXd());
    }
    return out;
}

void axis_frame_angles(const Eigen::Vector3d& axis, double* phi, double* theta)
{
    *phi = std::atan2(axis.y(), axis.x());
    *theta = std::atan2(std::hypot(axis.x(), axis.y()), axis.z());
}

Eigen::Matrix3d axis_frame(const Eigen::Vector3d& axis)
{
    double phi = 0.0;
    double theta = 0.0;
    axis_frame_angles(axis, &phi, &theta);
    return rot(Axis::Z, phi) * rot(Axis::Y, theta);
}

namespace {

// T as Trans(x) Trans(y) Trans(z) Rz(yaw) Ry(pitch) Rx(roll); skip_zero leaves out the
// factors whose value is exactly 0.
void push_frame(std::vector<Factor>* out, const Eigen::Isometry3d& T, const bool skip_zero)
{
    const Eigen::Vector3d p = T.translation();
    const Eigen::Vector3d rpy = matrix_to_rpy(T.linear());
    const Factor all[6] = {Factor::trans(Axis::X, p.x()), Factor::trans(Axis::Y, p.y()),
                           Factor::trans(Axis::Z, p.z()), Factor::rot(Axis::Z, rpy[2]),
                           Factor::rot(Axis::Y, rpy[1]),  Factor::rot(Axis::X, rpy[0])};
    for (const Factor& f : all) {
        if (!skip_zero || f.value != 0.0) {
            out->push_back(f);
        }
    }
}

// A URDF joint: its origin, then the motion about (along) its axis a as
// A Rz(q) A^T (A Tz(q) A^T) with A = Rz(phi) Ry(theta), A e_z = a.
void push_urdf_joint(Chain* c, const JointDesc& j, const int i)
{
    push_frame(&c->factors, j.origin, true);
    double phi = 0.0;
    double theta = 0.0;
    axis_frame_angles(j.axis, &phi, &theta);
    const bool turn_z = phi != 0.0;
    const bool turn_y = theta != 0.0;
    if (turn_z) {
        c->factors.push_back(Factor::rot(Axis::Z, phi));
    }
    if (turn_y) {
        c->factors.push_back(Factor::rot(Axis::Y, theta));
    }
    c->factors.push_back(Factor::joint_motion(i));
    if (turn_y) {
        c->factors.push_back(Factor::rot(Axis::Y, -theta));
    }
    if (turn_z) {
        c->factors.push_back(Factor::rot(Axis::Z, -phi));
    }
}

}  // namespace

Chain nominal_chain(const Robot& robot)
{
    Chain c;
    push_frame(&c.factors, robot.world_T_base, false);
    for (int i = 0; i < robot.joint_count(); ++i) {
        const JointDesc& j = robot.joints[static_cast<size_t>(i)];
        c.joint_types.push_back(j.type);
        if (robot.convention == Convention::URDF) {
            push_urdf_joint(&c, j, i);
            continue;
        }
        std::vector<Factor> z_part = {Factor::rot(Axis::Z, j.theta), Factor::trans(Axis::Z, j.d)};
        // The joint moves theta (R) or d (P); Rz and Tz about the same axis commute,
        // so the motion can stand right before them.
        z_part.insert(z_part.begin(), Factor::joint_motion(i));
        if (robot.convention == Convention::DH) {
            c.factors.insert(c.factors.end(), z_part.begin(), z_part.end());
            c.factors.push_back(Factor::trans(Axis::X, j.a));
            c.factors.push_back(Factor::rot(Axis::X, j.alpha));
            if (j.beta != 0.0) {  // Hayati (Eq. 16); absent, the chain is the plain D&H one
                c.factors.push_back(Factor::rot(Axis::Y, j.beta));
            }
        } else {
            c.factors.push_back(Factor::rot(Axis::X, j.alpha));
            c.factors.push_back(Factor::trans(Axis::X, j.a));
            c.factors.insert(c.factors.end(), z_part.begin(), z_part.end());
        }
    }
    if (robot.convention == Convention::URDF) {
        push_frame(&c.factors, robot.last_T_tip, true);
    }
    push_frame(&c.factors, robot.flange_T_tool, false);
    return c;
}

Eigen::VectorXd joints_to_si(const Robot& robot, const Eigen::VectorXd& q_file)
{
    Eigen::VectorXd q(q_file.size());
    for (Eigen::Index i = 0; i < q.size(); ++i) {
        q[i] = q_file[i] * robot.joint_to_si(static_cast<int>(i));
    }
    return q;
}

Eigen::VectorXd joints_from_si(const Robot& robot, const Eigen::VectorXd& q_si)
{
    Eigen::VectorXd q(q_si.size());
    for (Eigen::Index i = 0; i < q.size(); ++i) {
        q[i] = q_si[i] / robot.joint_to_si(static_cast<int>(i));
    }
    return q;
}

}  // namespace rcal
