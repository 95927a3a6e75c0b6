#include "model/urdf.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "model/geometry.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kMaxJoints = 8;  // INTERFACE §1: 1 to 8 joints

std::string attr(const tinyxml2::XMLElement* e, const char* name)
{
    const char* v = e->Attribute(name);
    return v == nullptr ? std::string() : std::string(v);
}

// "<joint name="j">" for messages.
std::string describe(const tinyxml2::XMLElement* e)
{
    const std::string name = attr(e, "name");
    return "<" + std::string(e->Name()) + (name.empty() ? "" : " name=\"" + name + "\"") + ">";
}

// The joint's <parent link> or <child link>.
std::string link_of(const UrdfDocument& doc, const tinyxml2::XMLElement* joint, const char* which)
{
    const tinyxml2::XMLElement* e = joint->FirstChildElement(which);
    if (e == nullptr) {
        doc.fail(joint, std::string("no <") + which + " link=...>");
    }
    const std::string link = attr(e, "link");
    if (link.empty()) {
        doc.fail(e, std::string("<") + which + "> of joint '" + attr(joint, "name") + "' has no link attribute");
    }
    return link;
}

}  // namespace

UrdfDocument::UrdfDocument(const std::string& path) : path_(path)
{
    const std::string text = read_file(path);
    if (doc_.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
        throw InputError(path, doc_.ErrorLineNum(), std::string("not valid XML: ") + doc_.ErrorStr());
    }
    const tinyxml2::XMLElement* root = doc_.RootElement();
    if (root == nullptr || std::string(root->Name()) != "robot") {
        throw InputError(path, root == nullptr ? 1 : root->GetLineNum(), "a URDF's root element must be <robot>");
    }
    std::set<std::string> link_names;
    std::set<std::string> joint_names;
    // Bounded by the document's size: each sibling is visited once.
    for (tinyxml2::XMLElement* e = doc_.RootElement()->FirstChildElement(); e != nullptr;
         e = e->NextSiblingElement()) {
        const std::string kind = e->Name();
        if (kind != "link" && kind != "joint") {
            continue;
        }
        const std::string name = attr(e, "name");
        if (name.empty()) {
            fail(e, "<" + kind + "> without a name");
        }
        if (!(kind == "link" ? link_names : joint_names).insert(name).second) {
            fail(e, kind + " name '" + name + "' used twice");
        }
        (kind == "link" ? links_ : joints_).push_back(e);
    }
    std::map<std::string, const tinyxml2::XMLElement*> parent_of;
    for (const tinyxml2::XMLElement* j : joints_) {
        const std::string parent = link_of(*this, j, "parent");
        const std::string child = link_of(*this, j, "child");
        for (const std::string& l : {parent, child}) {
            if (link_names.count(l) == 0) {
                fail(j, "link '" + l + "' is not a <link> of the file");
            }
        }
        const auto had = parent_of.emplace(child, j);
        if (!had.second) {
            fail(j, "link '" + child + "' is already the child of joint '" + attr(had.first->second, "name") +
                        "' (a URDF is a tree)");
        }
    }
    // No cycle: from every link, walking up parents ends at a root within as many steps
    // as there are joints.
    for (const tinyxml2::XMLElement* l : links_) {
        std::string at = attr(l, "name");
        size_t steps = 0;
        for (auto it = parent_of.find(at); it != parent_of.end(); it = parent_of.find(at)) {
            if (++steps > joints_.size()) {
                fail(it->second, "the joints form a cycle through link '" + at + "'");
            }
            at = link_of(*this, it->second, "parent");
        }
    }
}

void UrdfDocument::fail(const tinyxml2::XMLElement* e, const std::string& what) const
{
    throw InputError(path_, e->GetLineNum(), describe(e) + ": " + what);
}

bool UrdfDocument::has_link(const std::string& name) const
{
    for (const tinyxml2::XMLElement* l : links_) {
        if (attr(l, "name") == name) {
            return true;
        }
    }
    return false;
}

tinyxml2::XMLElement* UrdfDocument::parent_joint(const std::string& link) const
{
    for (tinyxml2::XMLElement* j : joints_) {
        if (attr(j->FirstChildElement("child"), "link") == link) {
            return j;
        }
    }
    return nullptr;
}

std::string UrdfDocument::root_of(const std::string& link) const
{
    std::string at = link;
    // Bounded: the constructor proved there is no cycle.
    for (const tinyxml2::XMLElement* j = parent_joint(at); j != nullptr; j = parent_joint(at)) {
        at = attr(j->FirstChildElement("parent"), "link");
    }
    return at;
}

std::vector<tinyxml2::XMLElement*> UrdfDocument::path_joints(const std::string& base, const std::string& tip)
{
    for (const std::string& l : {base, tip}) {
        if (!has_link(l)) {
            fail(doc_.RootElement(), "no <link name=\"" + l + "\"> (named as " +
                                         (l == base ? std::string("base_link") : std::string("tip_link")) +
                                         " of the robot description)");
        }
    }
    std::vector<tinyxml2::XMLElement*> up;
    std::string at = tip;
    while (at != base) {
        tinyxml2::XMLElement* j = parent_joint(at);
        if (j == nullptr) {
            fail(doc_.RootElement(), "no path of joints from base_link '" + base + "' down to tip_link '" + tip +
                                         "' ('" + tip + "' does not hang from '" + base + "')");
        }
        up.push_back(j);
        at = attr(j->FirstChildElement("parent"), "link");
    }
    return {up.rbegin(), up.rend()};
}

double UrdfDocument::number_attribute(const tinyxml2::XMLElement* e, const char* attribute,
                                      const std::string& where) const
{
    const char* v = e->Attribute(attribute);
    if (v == nullptr) {
        fail(e, where + ": no " + attribute + " attribute");
    }
    double x = 0.0;
    if (!parse_decimal(v, &x)) {
        fail(e, where + ": " + attribute + "=\"" + v + "\" is not a finite plain decimal number");
    }
    return x;
}

namespace {

// Three numbers separated by blanks, as URDF writes vectors.
Eigen::Vector3d vector3(const UrdfDocument& doc, const tinyxml2::XMLElement* e, const char* attribute,
                        const Eigen::Vector3d& absent)
{
    const char* v = e->Attribute(attribute);
    if (v == nullptr) {
        return absent;
    }
    std::istringstream in(v);
    std::string word;
    std::vector<double> xs;
    while (in >> word) {
        double x = 0.0;
        if (xs.size() == 3 || !parse_decimal(word, &x)) {
            doc.fail(e, std::string(attribute) + "=\"" + v + "\" must be 3 finite plain decimal numbers");
        }
        xs.push_back(x);
    }
    if (xs.size() != 3) {
        doc.fail(e, std::string(attribute) + "=\"" + v + "\" must be 3 finite plain decimal numbers");
    }
    return {xs[0], xs[1], xs[2]};
}

}  // namespace

Eigen::Isometry3d UrdfDocument::origin(const tinyxml2::XMLElement* joint) const
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const tinyxml2::XMLElement* o = joint->FirstChildElement("origin");
    if (o != nullptr) {
        T.translation() = vector3(*this, o, "xyz", Eigen::Vector3d::Zero());
        T.linear() = rpy_to_matrix(vector3(*this, o, "rpy", Eigen::Vector3d::Zero()));
    }
    return T;
}

Eigen::Vector3d UrdfDocument::axis(const tinyxml2::XMLElement* joint, bool* written_unit) const
{
    const tinyxml2::XMLElement* a = joint->FirstChildElement("axis");
    const Eigen::Vector3d v =
        a == nullptr ? Eigen::Vector3d::UnitX() : vector3(*this, a, "xyz", Eigen::Vector3d::UnitX());  // URDF default
    if (!(v.norm() > 1e-12)) {
        fail(a, "the axis of joint '" + attr(joint, "name") + "' is zero");
    }
    if (written_unit != nullptr) {
        *written_unit = v == v.normalized();
    }
    return v.normalized();
}

std::vector<JointDesc> read_urdf_chain(const std::string& path, const std::string& base_link,
                                       const std::string& tip_link, Eigen::Isometry3d* last_T_tip)
{
    UrdfDocument doc(path);
    std::vector<JointDesc> joints;
    Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed joints since the last movable one
    for (const tinyxml2::XMLElement* j : doc.path_joints(base_link, tip_link)) {
        const std::string name = attr(j, "name");
        const std::string type = attr(j, "type");
        const Eigen::Isometry3d origin = doc.origin(j);
        if (type == "fixed") {
            pending = pending * origin;
            continue;
        }
        if (type == "floating" || type == "planar") {
            doc.fail(j, type + " joint on the chain from '" + base_link + "' to '" + tip_link +
                            "': rcal calibrates revolute, continuous and prismatic joints only");
        }
        if (type != "revolute" && type != "continuous" && type != "prismatic") {
            doc.fail(j, "type=\"" + type + "\" is not a URDF joint type");
        }
        if (const tinyxml2::XMLElement* m = j->FirstChildElement("mimic")) {
            doc.fail(m, "joint '" + name + "' mimics joint '" + attr(m, "joint") +
                            "': rcal calibrates independently driven joints only");
        }
        JointDesc d;
        d.type = type == "prismatic" ? JointType::Prismatic : JointType::Revolute;
        d.name = name;
        d.line = j->GetLineNum();
        d.origin = pending * origin;
        d.axis = doc.axis(j);
        if (type == "continuous") {
            d.lower = -kPi;
            d.upper = kPi;
        } else {
            const tinyxml2::XMLElement* lim = j->FirstChildElement("limit");
            if (lim == nullptr) {
                doc.fail(j, "a " + type + " joint needs <limit lower=... upper=...>");
            }
            const std::string where = "limit of joint '" + name + "'";
            d.lower = lim->Attribute("lower") != nullptr ? doc.number_attribute(lim, "lower", where) : 0.0;
            d.upper = lim->Attribute("upper") != nullptr ? doc.number_attribute(lim, "upper", where) : 0.0;
            if (!(d.lower < d.upper)) {
                doc.fail(lim, where + ": lower must be below upper");
            }
        }
        joints.push_back(d);
        pending = Eigen::Isometry3d::Identity();
        if (joints.size() > kMaxJoints) {
            doc.fail(j, "the chain from '" + base_link + "' to '" + tip_link + "' has more than " +
                            std::to_string(kMaxJoints) + " movable joints");
        }
    }
    if (joints.empty()) {
        doc.fail(doc.robot(), "no revolute, continuous or prismatic joint between '" + base_link + "' and '" +
                                  tip_link + "'");
    }
    *last_T_tip = pending;
    return joints;
}

std::string urdf_number(const double v)
{
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g", v == 0.0 ? 0.0 : v);  // no "-0"
    return buf;
}

std::string urdf_xyz(const Eigen::Vector3d& v)
{
    return urdf_number(v.x()) + " " + urdf_number(v.y()) + " " + urdf_number(v.z());
}

std::string urdf_rpy(const Eigen::Matrix3d& R) { return urdf_xyz(matrix_to_rpy(R)); }

}  // namespace rcal
