#include "calibration/export.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "model/chain.hpp"
#include "model/error_model.hpp"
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

namespace rcal {

namespace {

std::string yaml_number(const double v)
{
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g", v == 0.0 ? 0.0 : v);
    return buf;
}

std::string yaml_frame(const Eigen::Isometry3d& T, const Units& u)
{
    const Eigen::Vector3d p = T.translation() / u.length_to_si;
    const Eigen::Vector3d r = matrix_to_rpy(T.linear()) / u.angle_to_si;
    return "{xyz: [" + yaml_number(p.x()) + ", " + yaml_number(p.y()) + ", " + yaml_number(p.z()) + "], rpy: [" +
           yaml_number(r.x()) + ", " + yaml_number(r.y()) + ", " + yaml_number(r.z()) + "]}";
}

// A unit vector perpendicular to z, as near to want as there is.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& z, const Eigen::Vector3d& want)
{
    Eigen::Vector3d x = want - want.dot(z) * z;
    if (x.norm() < 1e-6) {
        x = z.unitOrthogonal();
    }
    return x.normalized();
}

double angle_about(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& n)
{
    return std::atan2(a.cross(b).dot(n), a.dot(b));
}

}  // namespace

std::string export_dh(const Robot& robot, const Calibration& cal, const std::string& calibration_file)
{
    const size_t n = static_cast<size_t>(robot.joint_count());
    // Joint axes at q = 0 in the robot frame: C_i's origin and z.
    std::vector<Eigen::Vector3d> p, z;
    Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
    for (size_t i = 0; i < n; ++i) {
        C = C * from_firmware(cal.calibrated.link[i]);
        p.push_back(C.translation());
        z.push_back(C.linear().col(2));
    }
    const Eigen::Isometry3d tool0 = C * from_firmware(cal.calibrated.link[n]);
    // Frames F_0..F_n: F_{i-1} has z on joint i's axis; o, x their origins and x axes.
    std::vector<Eigen::Vector3d> o(n + 1), x(n + 1);
    for (size_t i = 0; i + 1 < n; ++i) {
        const Eigen::Vector3d c = z[i].cross(z[i + 1]);
        if (c.norm() < kParallelTolerance) {
            throw ComputeError("export --dh: the calibrated axes of joints " + std::to_string(i + 1) + " and " +
                               std::to_string(i + 2) + " are parallel (within " +
                               std::to_string(std::asin(kParallelTolerance) * 180.0 / M_PI).substr(0, 3) +
                               " deg): that link needs Hayati's beta, which a D&H table cannot hold; "
                               "export --urdf can");
        }
        // The common normal: feet on axis i+1 (and i): p_i + s z_i and p_{i+1} + t z_{i+1}.
        const Eigen::Vector3d xi = c.normalized();
        const Eigen::Vector3d w = p[i + 1] - p[i];
        const double t = -w.dot(z[i].cross(xi)) / z[i + 1].dot(z[i].cross(xi));  // (w + t z_{i+1}) in span(z_i, x)
        o[i + 1] = p[i + 1] + t * z[i + 1];
        x[i + 1] = xi;
    }
    // F_0 on axis 1 nearest the robot frame's origin, x as near the frame's x as there is.
    o[0] = p[0] - p[0].dot(z[0]) * z[0];
    x[0] = perpendicular(z[0], n > 1 ? x[1] : Eigen::Vector3d::UnitX());
    // F_n on axis n nearest the tool point, x toward it.
    const Eigen::Vector3d tp = tool0.translation();
    o[n] = p[n - 1] + (tp - p[n - 1]).dot(z[n - 1]) * z[n - 1];
    x[n] = perpendicular(z[n - 1], tool0.linear().col(0));
    const auto axis_of = [&](size_t k) { return z[std::min(k, n - 1)]; };  // z of F_k
    const auto frame = [&](size_t k) {
        Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
        const Eigen::Vector3d zk = axis_of(k);
        F.linear().col(0) = x[k];
        F.linear().col(1) = zk.cross(x[k]);
        F.linear().col(2) = zk;
        F.translation() = o[k];
        return F;
    };
    const Units& u = robot.units;
    std::ostringstream out;
    out << "# " << robot.name << " calibrated by rcal " RCAL_VERSION_STRING ": calibration " << calibration_file
        << " (" << cal.approach << ", " << cal.solver << ", " << cal.created << ")\n"
        << "# as a standard D&H table (rcal export --dh): the calibrated kinematics in the robot's frame, joint\n"
        << "# offsets in theta. A new description: its model hash is not the calibration's.\n"
        << "name: " << robot.name << "\nunits: {length: " << u.length << ", angle: " << u.angle
        << "}\nconvention: dh\nbase: " << yaml_frame(frame(0), u) << "\njoints:\n";
    for (size_t i = 1; i <= n; ++i) {
        const JointDesc& j = robot.joints[i - 1];
        const Eigen::Vector3d zp = axis_of(i - 1);
        const Eigen::Vector3d zi = axis_of(i);
        const Eigen::Vector3d xp = x[i - 1];
        const Eigen::Vector3d xi = x[i];
        const Eigen::Vector3d step = o[i] - o[i - 1];
        const double scale = j.type == JointType::Revolute ? u.angle_to_si : u.length_to_si;
        out << "  - {type: " << (j.type == JointType::Revolute ? "R" : "P")
            << ", theta: " << yaml_number(angle_about(xp, xi, zp) / u.angle_to_si)
            << ", d: " << yaml_number(step.dot(zp) / u.length_to_si)
            << ", a: " << yaml_number(step.dot(xi) / u.length_to_si)
            << ", alpha: " << yaml_number(angle_about(zp, zi, xi) / u.angle_to_si) << ", limits: ["
            << yaml_number(j.lower / scale) << ", " << yaml_number(j.upper / scale) << "]}\n";
    }
    out << "tool: " << yaml_frame(frame(n).inverse() * tool0, u) << "\nmeasure: "
        << (robot.measure == Measure::Position ? "position" : robot.measure == Measure::Axis ? "axis" : "pose")
        << "\n";
    // The table must be the calibrated chain.
    const Robot table = parse_robot(out.str(), "export --dh");
    const Chain chain = nominal_chain(table);
    for (int k = 0; k < 8; ++k) {
        Eigen::VectorXd q(robot.joint_count());
        for (Eigen::Index i = 0; i < q.size(); ++i) {
            const JointDesc& j = robot.joints[static_cast<size_t>(i)];
            q[i] = j.lower + (j.upper - j.lower) * (0.5 + 0.4 * std::sin(1.7 * k + 0.9 * static_cast<double>(i)));
        }
        const Eigen::Isometry3d a = chain.fk(q);
        Eigen::Isometry3d b = from_firmware(cal.calibrated.link[0]);
        for (size_t i = 0; i < n; ++i) {
            const Eigen::Index qi = static_cast<Eigen::Index>(i);
            Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
            if (robot.joints[i].type == JointType::Revolute) {
                M.linear() = rot(Axis::Z, q[qi]);
            } else {
                M.translation().z() = q[qi];
            }
            b = b * M * from_firmware(cal.calibrated.link[i + 1]);
        }
        if ((a.translation() - b.translation()).norm() > 1e-9 || rotation_log(a.linear().transpose() * b.linear()).norm() > 1e-9) {
            throw ComputeError("export --dh: internal: the D&H table of " + robot.name +
                               " does not reproduce the calibrated chain");
        }
    }
    return out.str();
}

}  // namespace rcal
