#include "calibration/export.hpp"

#include <cmath>

#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/urdf.hpp"
#include "rcal/rcal.h"
#include "util/errors.hpp"

namespace rcal {

namespace {

Eigen::Isometry3d rotation_only(const Eigen::Matrix3d& R)
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    return T;
}

// The transforms of export.hpp's comment: origins[i] (from K_{i-1}, with the fixed
// joints before joint i) and the tip (from K_n to tip_link).
struct CalibratedFrames {
    std::vector<Eigen::Isometry3d> origins;
    Eigen::Isometry3d tip = Eigen::Isometry3d::Identity();
};

CalibratedFrames calibrated_frames(const Robot& robot, const rcal_model_t& L)
{
    const size_t n = static_cast<size_t>(robot.joint_count());
    const std::vector<Eigen::Isometry3d> nominal = nominal_chain(robot).joint_frames_at_zero();
    std::vector<Eigen::Isometry3d> A(n, Eigen::Isometry3d::Identity());
    std::vector<Eigen::Isometry3d> Z(n, Eigen::Isometry3d::Identity());
    Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
    for (size_t i = 0; i < n; ++i) {
        if (robot.convention == Convention::URDF) {
            A[i] = rotation_only(axis_frame(robot.joints[i].axis));
        }
        C = C * from_firmware(L.link[i]);  // C_i: the calibrated joint frame at q = 0
        const Eigen::Isometry3d E = C.inverse() * nominal[i];
        const double phi = std::atan2(E.linear()(1, 0), E.linear()(0, 0));
        Z[i] = rotation_only(rot(Axis::Z, phi));
        Z[i].translation() = robot.joints[i].type == JointType::Revolute
                                 ? Eigen::Vector3d(0.0, 0.0, E.translation().z())
                                 : E.translation();
    }
    CalibratedFrames f;
    const Eigen::Isometry3d K0 = robot.world_T_base;
    f.origins.push_back(K0.inverse() * from_firmware(L.link[0]) * Z[0] * A[0].inverse());
    for (size_t i = 1; i < n; ++i) {
        f.origins.push_back(A[i - 1] * Z[i - 1].inverse() * from_firmware(L.link[i]) * Z[i] * A[i].inverse());
    }
    f.tip = A[n - 1] * Z[n - 1].inverse() * from_firmware(L.link[n]) * robot.flange_T_tool.inverse();
    return f;
}

void set_origin(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* joint, const Eigen::Isometry3d& T)
{
    tinyxml2::XMLElement* o = joint->FirstChildElement("origin");
    if (o == nullptr) {
        o = doc.NewElement("origin");
        tinyxml2::XMLElement* parent = joint->FirstChildElement("parent");
        // After <parent>/<child> reads like hand-written URDF; anywhere is valid.
        joint->InsertAfterChild(joint->FirstChildElement("child") != nullptr ? joint->FirstChildElement("child")
                                                                               : parent,
                                o);
    }
    o->SetAttribute("xyz", urdf_xyz(T.translation()).c_str());
    o->SetAttribute("rpy", urdf_rpy(T.linear()).c_str());
}

tinyxml2::XMLElement* new_joint(tinyxml2::XMLDocument& doc, const std::string& name, const char* type,
                                const std::string& parent, const std::string& child, const Eigen::Isometry3d& origin)
{
    tinyxml2::XMLElement* j = doc.NewElement("joint");
    j->SetAttribute("name", name.c_str());
    j->SetAttribute("type", type);
    j->InsertNewChildElement("parent")->SetAttribute("link", parent.c_str());
    j->InsertNewChildElement("child")->SetAttribute("link", child.c_str());
    set_origin(doc, j, origin);
    return j;
}

tinyxml2::XMLElement* new_link(tinyxml2::XMLDocument& doc, const std::string& name)
{
    tinyxml2::XMLElement* l = doc.NewElement("link");
    l->SetAttribute("name", name.c_str());
    return l;
}

std::string print(const tinyxml2::XMLDocument& doc)
{
    tinyxml2::XMLPrinter printer;
    doc.Print(&printer);
    return printer.CStr();
}

std::string header(const Robot& robot, const Calibration& cal, const std::string& calibration_file)
{
    return " Calibrated by rcal " RCAL_VERSION_STRING ": robot " + robot.name + " (model hash " +
           model_hash_text(cal.model_hash) + "), calibration " + calibration_file + " (" + cal.approach + ", " +
           cal.solver + ", " + cal.created +
           "). Each movable joint's <origin> on the chain and the fixed joint into the tip carry the calibrated "
           "kinematics; joint offsets are folded into the origins. ";
}

// The measurement frame G of the fit <- the robot's frame W.
Eigen::Isometry3d registration(const Calibration& cal) { return from_firmware(cal.registration); }

// Rewrites the robot's own URDF.
UrdfExport rewrite_urdf(const Robot& robot, const Calibration& cal, const CalibratedFrames& f,
                        const bool with_registration, const std::string& calibration_file)
{
    UrdfDocument doc(robot.urdf.path);
    UrdfExport out;
    const std::vector<tinyxml2::XMLElement*> path = doc.path_joints(robot.urdf.base_link, robot.urdf.tip_link);
    Eigen::Isometry3d fixed = Eigen::Isometry3d::Identity();  // fixed joints since the last movable one
    std::vector<tinyxml2::XMLElement*> tail;                   // the fixed joints after the last movable one
    size_t k = 0;
    for (tinyxml2::XMLElement* j : path) {
        if (std::string(j->Attribute("type")) == "fixed") {
            fixed = fixed * doc.origin(j);
            tail.push_back(j);
            continue;
        }
        set_origin(doc.xml(), j, fixed.inverse() * f.origins.at(k++));
        // The URDF axis is a unit vector; readers that do not normalise it (a
        // prismatic joint's travel scales with it) get one.
        bool unit = true;
        const Eigen::Vector3d axis = doc.axis(j, &unit);
        if (!unit) {
            j->FirstChildElement("axis")->SetAttribute("xyz", urdf_xyz(axis).c_str());
        }
        fixed = Eigen::Isometry3d::Identity();
        tail.clear();
    }
    if (!tail.empty()) {
        Eigen::Isometry3d before = Eigen::Isometry3d::Identity();
        for (size_t t = 0; t + 1 < tail.size(); ++t) {
            before = before * doc.origin(tail[t]);
        }
        set_origin(doc.xml(), tail.back(), before.inverse() * f.tip);
    } else {
        const std::string tip = "rcal_tip";
        if (doc.has_link(tip)) {
            throw InputError(robot.urdf.path, 1, "tip_link '" + robot.urdf.tip_link +
                                                     "' is a movable joint's child and the file already has a link "
                                                     "'rcal_tip': nowhere to put the calibrated tip");
        }
        doc.robot()->InsertEndChild(new_joint(doc.xml(), "rcal_tip_joint", "fixed", robot.urdf.tip_link, tip, f.tip));
        doc.robot()->InsertEndChild(new_link(doc.xml(), tip));
        out.notes.push_back("tip_link '" + robot.urdf.tip_link +
                            "' is the child of the last movable joint: the calibrated tip is the new link "
                            "'rcal_tip' (use tip_link: rcal_tip with the same tool)");
    }
    if (with_registration) {
        const std::string name = !doc.has_link("world") ? "world" : !doc.has_link("tracker") ? "tracker" : "";
        if (name.empty()) {
            throw InputError(robot.urdf.path, 1, "the file has links 'world' and 'tracker' already: no name for "
                                                 "the measurement frame");
        }
        const std::string root = doc.root_of(robot.urdf.base_link);
        Eigen::Isometry3d root_T_base = Eigen::Isometry3d::Identity();
        if (root != robot.urdf.base_link) {
            for (const tinyxml2::XMLElement* j : doc.path_joints(root, robot.urdf.base_link)) {
                if (std::string(j->Attribute("type")) != "fixed") {
                    doc.fail(j, "a movable joint above base_link '" + robot.urdf.base_link +
                                    "': the measurement frame cannot be attached to the root '" + root + "'");
                }
                root_T_base = root_T_base * doc.origin(j);
            }
        }
        const Eigen::Isometry3d G_T_root = registration(cal) * robot.world_T_base * root_T_base.inverse();
        doc.robot()->InsertEndChild(new_link(doc.xml(), name));
        doc.robot()->InsertEndChild(new_joint(doc.xml(), name + "_to_" + root, "fixed", name, root, G_T_root));
        out.notes.push_back("the measurement frame of the fit is link '" + name + "', fixed to '" + root + "'");
    }
    doc.robot()->InsertFirstChild(doc.xml().NewComment(header(robot, cal, calibration_file).c_str()));
    out.text = print(doc.xml());
    return out;
}

// A URDF generated from a D&H robot's calibrated chain.
UrdfExport generate_urdf(const Robot& robot, const Calibration& cal, const CalibratedFrames& f,
                         const bool with_registration, const std::string& calibration_file)
{
    tinyxml2::XMLDocument doc;
    doc.InsertEndChild(doc.NewDeclaration());
    tinyxml2::XMLElement* r = doc.NewElement("robot");
    r->SetAttribute("name", robot.name.c_str());
    doc.InsertEndChild(r);
    r->InsertEndChild(doc.NewComment((header(robot, cal, calibration_file) +
                                      "Generated from the D&H description: base_link is its frame 0, flange its "
                                      "frame n, tool0 its tool. Effort and velocity limits are not rcal's to know "
                                      "(0). ")
                                         .c_str()));
    r->InsertEndChild(new_link(doc, "base_link"));
    std::string parent = "base_link";
    for (int i = 0; i < robot.joint_count(); ++i) {
        const JointDesc& jd = robot.joints[static_cast<size_t>(i)];
        const std::string child = "link" + std::to_string(i + 1);
        tinyxml2::XMLElement* j =
            new_joint(doc, "joint" + std::to_string(i + 1), jd.type == JointType::Revolute ? "revolute" : "prismatic",
                      parent, child, f.origins[static_cast<size_t>(i)]);
        j->InsertNewChildElement("axis")->SetAttribute("xyz", "0 0 1");
        tinyxml2::XMLElement* lim = j->InsertNewChildElement("limit");
        lim->SetAttribute("lower", urdf_number(jd.lower).c_str());
        lim->SetAttribute("upper", urdf_number(jd.upper).c_str());
        lim->SetAttribute("effort", "0");
        lim->SetAttribute("velocity", "0");
        r->InsertEndChild(j);
        r->InsertEndChild(new_link(doc, child));
        parent = child;
    }
    r->InsertEndChild(new_joint(doc, "flange_joint", "fixed", parent, "flange", f.tip));
    r->InsertEndChild(new_link(doc, "flange"));
    r->InsertEndChild(new_joint(doc, "tool0_joint", "fixed", "flange", "tool0", robot.flange_T_tool));
    r->InsertEndChild(new_link(doc, "tool0"));
    UrdfExport out;
    if (with_registration) {
        r->InsertEndChild(new_link(doc, "world"));
        r->InsertEndChild(new_joint(doc, "world_to_base_link", "fixed", "world", "base_link",
                                    registration(cal) * robot.world_T_base));
        out.notes.push_back("the measurement frame of the fit is link 'world', fixed to 'base_link'");
    }
    out.notes.push_back("read it back with urdf: {file, base_link: base_link, tip_link: flange} and the same base "
                        "and tool");
    out.text = print(doc);
    return out;
}

}  // namespace

UrdfExport export_urdf(const Robot& robot, const Calibration& cal, const bool with_registration,
                       const std::string& calibration_file)
{
    if (static_cast<int>(cal.calibrated.joint_count) != robot.joint_count()) {
        throw InputError(calibration_file + ": the calibration has " + std::to_string(cal.calibrated.joint_count) +
                         " joints, " + robot.name + " has " + std::to_string(robot.joint_count()));
    }
    const CalibratedFrames f = calibrated_frames(robot, cal.calibrated);
    return robot.convention == Convention::URDF ? rewrite_urdf(robot, cal, f, with_registration, calibration_file)
                                                : generate_urdf(robot, cal, f, with_registration, calibration_file);
}

}  // namespace rcal
