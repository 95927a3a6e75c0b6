// A URDF's forward kinematics as ROS's own parser (urdfdom) reads the file, multiplied
// out here: the independent truth of the URDF tests. Include before rcal_test.h.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <urdf_parser/urdf_parser.h>

namespace rcal_test {

inline Eigen::Isometry3d from_urdf_pose(const urdf::Pose& p)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
    return T;
}

/// base_T_tip(q) of the URDF at path: the joints from base down to tip, each
/// Origin * Motion(unit axis, q) (Rodrigues for revolute and continuous, axis * q for
/// prismatic; the axis normalised, as the URDF spec and ROS's KDL parser have it), q per movable joint in base-to-tip order. *ok false when the file
/// does not parse, the path does not exist or q has the wrong size.
inline Eigen::Isometry3d urdfdom_fk(const std::string& path, const std::string& base, const std::string& tip,
                                    const Eigen::VectorXd& q, bool* ok)
{
    *ok = false;
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
    if (!model || !model->getLink(tip)) {
        return Eigen::Isometry3d::Identity();
    }
    std::vector<urdf::JointConstSharedPtr> up;
    for (urdf::LinkConstSharedPtr l = model->getLink(tip); l->name != base; l = l->getParent()) {
        if (!l->parent_joint) {
            return Eigen::Isometry3d::Identity();
        }
        up.push_back(l->parent_joint);
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    Eigen::Index k = 0;
    for (auto it = up.rbegin(); it != up.rend(); ++it) {
        const urdf::Joint& j = **it;
        T = T * from_urdf_pose(j.parent_to_joint_origin_transform);
        if (j.type == urdf::Joint::FIXED) {
            continue;
        }
        if (k >= q.size()) {
            return Eigen::Isometry3d::Identity();
        }
        const Eigen::Vector3d u = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z).normalized();
        const double v = q[k++];
        Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
        if (j.type == urdf::Joint::PRISMATIC) {
            M.translation() = u * v;
        } else {
            Eigen::Matrix3d K;
            K << 0, -u.z(), u.y(), u.z(), 0, -u.x(), -u.y(), u.x(), 0;
            M.linear() = Eigen::Matrix3d::Identity() + std::sin(v) * K + (1 - std::cos(v)) * K * K;
        }
        T = T * M;
    }
    *ok = k == q.size();
    return T;
}

}  // namespace rcal_test

namespace rcal_test {

/// The same; a file urdfdom cannot read along base -> tip aborts the test, saying so.
inline Eigen::Isometry3d urdfdom_fk(const std::string& path, const std::string& base, const std::string& tip,
                                    const Eigen::VectorXd& q)
{
    bool ok = false;
    const Eigen::Isometry3d T = urdfdom_fk(path, base, tip, q, &ok);
    if (!ok) {
        std::fprintf(stderr, "urdfdom cannot read the chain %s -> %s of %s\n", base.c_str(), tip.c_str(), path.c_str());
        std::abort();
    }
    return T;
}

}  // namespace rcal_test
