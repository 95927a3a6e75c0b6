#include "calibration/export.hpp"

#include <algorithm>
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
ExportedFile rewrite_urdf(const Robot& robot, const Calibration& cal, const CalibratedFrames& f,
                        const bool with_registration, const std::string& calibration_file)
{
    UrdfDocument doc(robot.urdf.path);
    ExportedFile out;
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
ExportedFile generate_urdf(const Robot& robot, const Calibration& cal, const CalibratedFrames& f,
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
    ExportedFile out;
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

ExportedFile export_urdf(const Robot& robot, const Calibration& cal, const bool with_registration,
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

// A frame of the D&H table in the robot frame: z on a joint axis, origin on its line.
struct DhFrame {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
};

// One row of the table: A = Rz(theta) Tz(d) Tx(a) Rx(alpha) [Ry(beta)] from one frame
// to the next; hayati says the row carries beta (Eq. 16).
struct DhRow {
    double theta = 0.0, d = 0.0, a = 0.0, alpha = 0.0, beta = 0.0;
    bool hayati = false;
};

DhFrame frame_of(const Eigen::Vector3d& x, const Eigen::Vector3d& z, const Eigen::Vector3d& o)
{
    DhFrame F;
    F.R.col(0) = x;
    F.R.col(1) = z.cross(x);
    F.R.col(2) = z;
    F.o = o;
    return F;
}

// The link from frame F (z on axis i) to the axis line (p, z) of joint i+1 (Eq. 18):
// D&H (Eq. 15) where the axes are not parallel, the next frame at the foot of their
// common normal; Hayati (Eq. 16) where they are parallel within kParallelTolerance,
// d = 0 and the next frame where axis i+1 crosses the plane through F's origin normal
// to axis i, so that no parameter runs off as the axes come parallel. The next x
// points the way of want_x (the nominal frame's), so the signs of a and alpha and the
// theta read like the nominal table's. *next: the frame the row ends in.
DhRow link_to(const DhFrame& F, const Eigen::Vector3d& p, const Eigen::Vector3d& z, const Eigen::Vector3d& want_x,
              DhFrame* next)
{
    const Eigen::Vector3d zp = F.R.col(2);
    const Eigen::Vector3d xp = F.R.col(0);
    const Eigen::Vector3d c = zp.cross(z);
    DhRow row;
    if (c.norm() >= kParallelTolerance) {
        const Eigen::Vector3d x = c.normalized() * (c.dot(want_x) < 0.0 ? -1.0 : 1.0);
        // Closest points F.o + s zp and p + t z.
        const Eigen::Vector3d w0 = F.o - p;
        const double cz = zp.dot(z);
        const double den = 1.0 - cz * cz;
        const double s = (cz * z.dot(w0) - zp.dot(w0)) / den;
        const double t = (z.dot(w0) - cz * zp.dot(w0)) / den;
        const Eigen::Vector3d o = p + t * z;
        row.theta = angle_about(xp, x, zp);
        row.d = s;
        row.a = (o - (F.o + s * zp)).dot(x);
        row.alpha = angle_about(zp, z, x);
        *next = frame_of(x, z, o);
        return row;
    }
    row.hayati = true;
    const Eigen::Vector3d o = p + ((F.o - p).dot(zp) / z.dot(zp)) * z;
    const Eigen::Vector3d w = o - F.o;
    Eigen::Vector3d x = w.norm() > 1e-12 ? Eigen::Vector3d(w.normalized()) : xp;  // coincident axes: a = 0
    if (x.dot(want_x) < 0.0) {
        x = -x;
    }
    row.a = w.dot(x);
    row.theta = angle_about(xp, x, zp);
    const Eigen::Matrix3d Rint = frame_of(x, zp, o).R;
    const Eigen::Vector3d u = Rint.transpose() * z;  // R(x, alpha) R(y, beta) e_z = u
    row.beta = std::asin(std::clamp(u.x(), -1.0, 1.0));
    row.alpha = std::atan2(-u.y(), u.z());
    next->R = Rint * rot(Axis::X, row.alpha) * rot(Axis::Y, row.beta);
    next->o = o;
    return row;
}

}  // namespace

ExportedFile export_dh(const Robot& robot, const Calibration& cal, const std::string& calibration_file)
{
    const size_t n = static_cast<size_t>(robot.joint_count());
    // Joint axes at q = 0 in the robot frame: the calibrated joint frame C_i's origin and z.
    std::vector<Eigen::Vector3d> p, z;
    Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
    for (size_t i = 0; i < n; ++i) {
        C = C * from_firmware(cal.calibrated.link[i]);
        p.push_back(C.translation());
        z.push_back(C.linear().col(2));
    }
    const Eigen::Isometry3d tool0 = C * from_firmware(cal.calibrated.link[n]);
    // The nominal robot's frames, that the table's stay near: each joint's frame right
    // before its motion (for a dh robot its D&H frames; for mdh, frame i-1's x is frame
    // i's), and the flange (the frame the tool is given in).
    const Chain nominal = nominal_chain(robot);
    const std::vector<Eigen::Isometry3d> nominal_frames = nominal.joint_frames_at_zero();
    const auto want_x = [&](size_t i) {  // for F_i, i < n
        const size_t k = robot.convention == Convention::MDH && i > 0 ? i - 1 : i;
        return Eigen::Vector3d(nominal_frames[k].linear().col(0));
    };
    const Eigen::Isometry3d flange =
        nominal.fk(Eigen::VectorXd::Zero(robot.joint_count())) * robot.flange_T_tool.inverse();
    // F_0 on axis 1 nearest the nominal frame's origin, x as near its x as there is.
    const Eigen::Vector3d o0 = p[0] + (nominal_frames[0].translation() - p[0]).dot(z[0]) * z[0];
    const DhFrame F0 = frame_of(perpendicular(z[0], want_x(0)), z[0], o0);
    std::vector<DhRow> rows;
    DhFrame F = F0;
    for (size_t i = 0; i + 1 < n; ++i) {
        DhFrame next;
        rows.push_back(link_to(F, p[i + 1], z[i + 1], want_x(i + 1), &next));
        F = next;
    }
    // The last row: F_n on axis n nearest the nominal flange, x as near its x.
    {
        const Eigen::Vector3d zp = F.R.col(2);
        DhRow row;
        row.d = (flange.translation() - F.o).dot(zp);
        const Eigen::Vector3d x = perpendicular(zp, flange.linear().col(0));
        row.theta = angle_about(F.R.col(0), x, zp);
        rows.push_back(row);
        F = frame_of(x, zp, F.o + row.d * zp);
    }
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.linear() = F0.R;
    base.translation() = F0.o;
    Eigen::Isometry3d Fn = Eigen::Isometry3d::Identity();
    Fn.linear() = F.R;
    Fn.translation() = F.o;

    const Units& u = robot.units;
    std::ostringstream out;
    out << "# " << robot.name << " calibrated by rcal " RCAL_VERSION_STRING ": calibration " << calibration_file
        << " (" << cal.approach << ", " << cal.solver << ", " << cal.created << ")\n"
        << "# as a D&H table (rcal export --dh): the calibrated kinematics in the robot's frame, joint offsets\n"
        << "# in theta; a row with beta is Hayati's (axes parallel to the next joint's). A new description:\n"
        << "# its model hash is not the calibration's.\n"
        << "name: " << robot.name << "\nunits: {length: " << u.length << ", angle: " << u.angle
        << "}\nconvention: dh\nbase: " << yaml_frame(base, u) << "\njoints:\n";
    for (size_t i = 0; i < n; ++i) {
        const JointDesc& j = robot.joints[i];
        const DhRow& r = rows[i];
        const double scale = j.type == JointType::Revolute ? u.angle_to_si : u.length_to_si;
        out << "  - {type: " << (j.type == JointType::Revolute ? "R" : "P")
            << ", theta: " << yaml_number(r.theta / u.angle_to_si) << ", d: " << yaml_number(r.d / u.length_to_si)
            << ", a: " << yaml_number(r.a / u.length_to_si) << ", alpha: " << yaml_number(r.alpha / u.angle_to_si);
        if (r.hayati) {
            out << ", beta: " << yaml_number(r.beta / u.angle_to_si);
        }
        out << ", limits: [" << yaml_number(j.lower / scale) << ", " << yaml_number(j.upper / scale) << "]}\n";
    }
    out << "tool: " << yaml_frame(Fn.inverse() * tool0, u) << "\nmeasure: "
        << (robot.measure == Measure::Position ? "position" : robot.measure == Measure::Axis ? "axis" : "pose")
        << "\n";
    if (robot.encoder_noise.given()) {  // the same sensors on the calibrated table
        std::string keys;
        if (robot.encoder_noise.revolute > 0.0) {
            keys += "revolute: " + yaml_number(robot.encoder_noise.revolute / u.angle_to_si);
        }
        if (robot.encoder_noise.prismatic > 0.0) {
            keys += (keys.empty() ? "" : ", ") + std::string("prismatic: ") +
                    yaml_number(robot.encoder_noise.prismatic / u.length_to_si);
        }
        out << "encoder_noise: {" << keys << "}\n";
    }
    // The table must be the calibrated chain: each joint axis on the calibrated line,
    // then the poses. A joint that is not names itself (exit 1, nothing written).
    const Robot table = parse_robot(out.str(), "export --dh");
    const Chain chain = nominal_chain(table);
    const std::vector<Eigen::Isometry3d> axes = chain.joint_frames_at_zero();
    for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d zt = axes[i].linear().col(2);
        const Eigen::Vector3d off = axes[i].translation() - p[i];
        const double tilt = zt.cross(z[i]).norm();
        const double miss = (off - off.dot(z[i]) * z[i]).norm();
        if (!(tilt <= 1e-9 && (miss <= 1e-9 || robot.joints[i].type == JointType::Prismatic))) {
            throw ComputeError("export --dh: joint " + std::to_string(i + 1) + " of " + robot.name +
                               " cannot be represented: its axis in the D&H table is " + std::to_string(miss) +
                               " m and " + std::to_string(tilt) + " rad off the calibrated one (rounding in " +
                               (i > 0 && rows[i - 1].hayati ? "Hayati's" : "D&H's") + " link to it)");
        }
    }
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
        if ((a.translation() - b.translation()).norm() > 1e-9 ||
            rotation_log(a.linear().transpose() * b.linear()).norm() > 1e-9) {
            throw ComputeError("export --dh: the tool of " + robot.name +
                               " cannot be represented: the D&H table's pose differs from the calibrated chain's by " +
                               std::to_string((a.translation() - b.translation()).norm()) + " m");
        }
    }
    ExportedFile file;
    file.text = out.str();
    std::string hayati;
    for (size_t i = 0; i < n; ++i) {
        hayati += rows[i].hayati ? (hayati.empty() ? "" : ", ") + std::to_string(i + 1) : "";
    }
    if (!hayati.empty()) {
        file.notes.push_back("Hayati rows (beta; an axis parallel to the next joint's): " + hayati);
        file.notes.push_back("to fit this table again use --approach edh (or inc): modinc keeps an ill-conditioned "
                             "set where axes are nearly, not exactly, parallel");
    }
    return file;
}

}  // namespace rcal
