// URDF (the ROS robot description, https://wiki.ros.org/urdf/XML) read as the chain of
// a robot description (INTERFACE §1, "urdf"), with tinyxml2 so every element keeps its
// line for messages and the document can be written back with its comments, links,
// visuals and everything else rcal does not touch (calibration/export.hpp).
//
// Of the file rcal uses: <link name>, and per <joint name type>: <parent link>, <child
// link>, <origin xyz rpy> (default 0), <axis xyz> (default 1 0 0, normalised), <limit
// lower upper> and <mimic>. The chain is the path of joints from base_link down to
// tip_link. The URDF's forward kinematics of that path (the ROS convention):
//   base_link_T_tip_link(q) = prod_k  Origin_k * Motion_k(q_k)
//   Origin_k  = Trans(xyz) * Rz(yaw) Ry(pitch) Rx(roll)   (the joint's <origin>)
//   Motion_k  = Rot(axis, q) (revolute, continuous), Trans(axis * q) (prismatic),
//               identity (fixed).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <tinyxml2.h>

#include "model/robot.hpp"

namespace rcal {

/// A loaded URDF document with its tree checked: one <robot> root, unique link and joint
/// names, every joint's parent and child a declared link, no link the child of two
/// joints, no cycle. Throws InputError "FILE:LINE: <element name=...>: what" otherwise.
class UrdfDocument {
public:
    explicit UrdfDocument(const std::string& path);
    UrdfDocument(const UrdfDocument&) = delete;
    UrdfDocument& operator=(const UrdfDocument&) = delete;

    const std::string& path() const { return path_; }
    tinyxml2::XMLDocument& xml() { return doc_; }
    tinyxml2::XMLElement* robot() { return doc_.RootElement(); }

    /// True when the file declares <link name="name">.
    bool has_link(const std::string& name) const;
    /// The <joint> elements from base down to tip, in order (fixed ones included).
    /// Throws InputError when either link is missing or tip is not below base.
    std::vector<tinyxml2::XMLElement*> path_joints(const std::string& base, const std::string& tip);
    /// The link with no parent joint that base hangs from (the tree's root).
    std::string root_of(const std::string& link) const;

    /// Throws InputError "FILE:LINE: <joint name="...">: what" for element e.
    [[noreturn]] void fail(const tinyxml2::XMLElement* e, const std::string& what) const;
    /// The joint's <origin> (identity when absent); bad numbers throw naming the element.
    Eigen::Isometry3d origin(const tinyxml2::XMLElement* joint) const;
    /// The joint's unit <axis> (1 0 0 when absent); a zero or bad axis throws.
    /// *written_unit (if given) tells whether the file wrote it as a unit vector.
    Eigen::Vector3d axis(const tinyxml2::XMLElement* joint, bool* written_unit = nullptr) const;
    /// A number attribute of e; throws naming the element when absent (and required)
    /// or not a plain decimal.
    double number_attribute(const tinyxml2::XMLElement* e, const char* attribute, const std::string& where) const;

private:
    std::string path_;
    tinyxml2::XMLDocument doc_;
    std::vector<tinyxml2::XMLElement*> links_;
    std::vector<tinyxml2::XMLElement*> joints_;
    /// Per link name: the joint whose child it is (nullptr for a root).
    tinyxml2::XMLElement* parent_joint(const std::string& link) const;
};

/// The chain base_link -> tip_link of the URDF at path as rcal's joints (convention
/// URDF): the movable joints in order, each with its origin (the fixed joints before it
/// folded in), unit axis, type, limits from <limit> (continuous: +-pi) and its URDF
/// name and line; *last_T_tip gets the fixed joints after the last movable one.
/// Mimic, floating and planar joints on the path, no movable joint, or more than 8
/// throw InputError naming file, line and joint.
std::vector<JointDesc> read_urdf_chain(const std::string& path, const std::string& base_link,
                                       const std::string& tip_link, Eigen::Isometry3d* last_T_tip);

/// A number as URDF attribute text, 17 significant digits (reads back the same double).
std::string urdf_number(double v);
/// "xyz" and "rpy" attribute text of a transform, 17 significant digits.
std::string urdf_xyz(const Eigen::Vector3d& v);
std::string urdf_rpy(const Eigen::Matrix3d& R);

}  // namespace rcal
