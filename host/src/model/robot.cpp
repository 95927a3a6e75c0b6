#include "model/robot.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "model/geometry.hpp"
#include "model/urdf.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

int Robot::revolute_count() const
{
    int n = 0;
    for (const auto& j : joints) {
        n += (j.type == JointType::Revolute) ? 1 : 0;
    }
    return n;
}

int Robot::prismatic_count() const { return joint_count() - revolute_count(); }

std::string Robot::joint_string() const
{
    std::string s;
    for (const auto& j : joints) {
        s += (j.type == JointType::Revolute) ? 'R' : 'P';
    }
    return s;
}

double Robot::joint_to_si(const int i) const
{
    return joints.at(static_cast<size_t>(i)).type == JointType::Revolute ? units.angle_to_si : units.length_to_si;
}

namespace {

constexpr double kDefaultAngleLimit = 3.14159265358979323846;  // +-180 deg
constexpr double kDefaultLengthLimit = 1000.0;                   // +-1000 length units

class Reader {
public:
    explicit Reader(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void fail(const YAML::Node& node, const std::string& what) const
    {
        throw InputError(file_, node.Mark().line + 1, what);
    }

    // Checks a mapping has exactly the allowed keys, each once, and the required ones.
    void keys(const YAML::Node& map, const std::string& where, const std::vector<std::string>& required,
              const std::vector<std::string>& optional) const
    {
        if (!map.IsMap()) {
            fail(map, where + " must be a mapping");
        }
        std::set<std::string> seen;
        for (const auto& kv : map) {
            const std::string key = kv.first.Scalar();
            bool known = false;
            for (const auto& k : required) {
                known = known || (k == key);
            }
            for (const auto& k : optional) {
                known = known || (k == key);
            }
            if (!known) {
                std::string all;
                for (const auto& k : required) {
                    all += (all.empty() ? "" : ", ") + k;
                }
                for (const auto& k : optional) {
                    all += (all.empty() ? "" : ", ") + k;
                }
                fail(kv.first, "unknown key '" + key + "' in " + where + " (expected: " + all + ")");
            }
            if (!seen.insert(key).second) {
                fail(kv.first, "key '" + key + "' repeated in " + where);
            }
        }
        for (const auto& k : required) {
            if (seen.count(k) == 0) {
                fail(map, "missing key '" + k + "' in " + where);
            }
        }
    }

    std::string text(const YAML::Node& node, const std::string& field) const
    {
        if (!node.IsScalar()) {
            fail(node, field + " must be a text value");
        }
        return node.Scalar();
    }

    double number(const YAML::Node& node, const std::string& field) const
    {
        if (!node.IsScalar()) {
            fail(node, field + " must be a number");
        }
        const std::string& s = node.Scalar();
        double v = 0.0;
        if (!parse_decimal(s, &v)) {
            fail(node, is_decimal_number(s) || spells_non_finite(s)
                           ? field + " must be finite, not '" + s + "'"
                           : field + " must be a number (plain decimal), not '" + s + "'");
        }
        return v;
    }

    Eigen::Vector3d vec3(const YAML::Node& node, const std::string& field) const
    {
        if (!node.IsSequence() || node.size() != 3) {
            fail(node, field + " must be a list of 3 numbers");
        }
        return {number(node[0], field + "[0]"), number(node[1], field + "[1]"), number(node[2], field + "[2]")};
    }

    Eigen::Isometry3d frame(const YAML::Node& node, const std::string& field, const Units& u) const
    {
        keys(node, field, {"xyz", "rpy"}, {});
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation() = vec3(node["xyz"], field + ".xyz") * u.length_to_si;
        T.linear() = rpy_to_matrix(vec3(node["rpy"], field + ".rpy") * u.angle_to_si);
        return T;
    }

private:
    std::string file_;
};

// `urdf: {file, base_link, tip_link}` and the optional `limits:` of a URDF robot.
void read_urdf(const Reader& rd, const YAML::Node& root, const std::string& file, Robot* robot)
{
    const YAML::Node u = root["urdf"];
    rd.keys(u, "urdf", {"file", "base_link", "tip_link"}, {});
    robot->urdf.file = rd.text(u["file"], "urdf.file");
    robot->urdf.base_link = rd.text(u["base_link"], "urdf.base_link");
    robot->urdf.tip_link = rd.text(u["tip_link"], "urdf.tip_link");
    // Relative to the YAML file's folder.
    const size_t slash = file.rfind('/');
    robot->urdf.path = (robot->urdf.file.empty() || robot->urdf.file[0] == '/' || slash == std::string::npos)
                           ? robot->urdf.file
                           : file.substr(0, slash + 1) + robot->urdf.file;
    robot->joints = read_urdf_chain(robot->urdf.path, robot->urdf.base_link, robot->urdf.tip_link, &robot->last_T_tip);
    const YAML::Node lim = root["limits"];
    if (!lim) {
        return;
    }
    if (!lim.IsSequence() || lim.size() != robot->joints.size()) {
        rd.fail(lim, "limits must be a list of " + std::to_string(robot->joints.size()) +
                         " [lower, upper] pairs, one per movable joint of the URDF chain");
    }
    for (size_t i = 0; i < lim.size(); ++i) {
        const std::string where = "limits[" + std::to_string(i) + "]";
        JointDesc& j = robot->joints[i];
        const double scale = (j.type == JointType::Revolute) ? robot->units.angle_to_si : robot->units.length_to_si;
        if (!lim[i].IsSequence() || lim[i].size() != 2) {
            rd.fail(lim[i], where + " must be [lower, upper]");
        }
        j.lower = rd.number(lim[i][0], where + "[0]") * scale;
        j.upper = rd.number(lim[i][1], where + "[1]") * scale;
        if (!(j.lower < j.upper)) {
            rd.fail(lim[i], where + ": lower must be below upper");
        }
    }
}

}  // namespace

namespace {

// encoder_noise: {revolute: A, prismatic: B}: one key per joint type the robot has,
// none for a type it lacks, each > 0 in the file's angle / length unit.
void read_encoder_noise(const Reader& rd, const YAML::Node& node, Robot* robot)
{
    const bool has_r = robot->revolute_count() > 0;
    const bool has_p = robot->prismatic_count() > 0;
    std::vector<std::string> required;
    if (has_r) {
        required.emplace_back("revolute");
    }
    if (has_p) {
        required.emplace_back("prismatic");
    }
    rd.keys(node, "encoder_noise (one key per joint type of this robot)", required, {});
    const auto positive = [&](const char* key, const double to_si) {
        const double v = rd.number(node[key], std::string("encoder_noise.") + key);
        if (!(v > 0.0)) {
            rd.fail(node[key], std::string("encoder_noise.") + key + " must be > 0 (one joint reading's standard "
                                                                    "deviation)");
        }
        return v * to_si;
    };
    if (has_r) {
        robot->encoder_noise.revolute = positive("revolute", robot->units.angle_to_si);
    }
    if (has_p) {
        robot->encoder_noise.prismatic = positive("prismatic", robot->units.length_to_si);
    }
}

}  // namespace

Robot parse_robot(const std::string& text, const std::string& file)
{
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        throw InputError(file, e.mark.line + 1, "not valid YAML: " + e.msg);
    }
    const Reader rd(file);
    if (!root.IsDefined() || root.IsNull()) {
        throw InputError(file, 1, "empty robot description");
    }
    const bool urdf = root.IsMap() && root["urdf"];
    if (urdf) {
        rd.keys(root, "the robot description", {"name", "units", "urdf", "base", "tool", "measure"},
                {"limits", "encoder_noise"});
    } else {
        rd.keys(root, "the robot description", {"name", "units", "convention", "base", "joints", "tool", "measure"},
                {"encoder_noise"});
    }

    Robot robot;
    robot.source = file;
    robot.name = rd.text(root["name"], "name");

    const YAML::Node units = root["units"];
    rd.keys(units, "units", {"length", "angle"}, {});
    robot.units.length = rd.text(units["length"], "units.length");
    robot.units.angle = rd.text(units["angle"], "units.angle");
    robot.units.length_to_si = length_unit_to_si(robot.units.length);
    if (robot.units.length_to_si == 0.0) {
        rd.fail(units["length"], "units.length must be mm or m, not '" + robot.units.length + "'");
    }
    robot.units.angle_to_si = angle_unit_to_si(robot.units.angle);
    if (robot.units.angle_to_si == 0.0) {
        rd.fail(units["angle"], "units.angle must be deg or rad, not '" + robot.units.angle + "'");
    }

    if (urdf) {
        robot.convention = Convention::URDF;
    } else {
        const std::string conv = rd.text(root["convention"], "convention");
        if (conv == "dh") {
            robot.convention = Convention::DH;
        } else if (conv == "mdh") {
            robot.convention = Convention::MDH;
        } else {
            rd.fail(root["convention"], "convention must be dh or mdh, not '" + conv + "'");
        }
    }

    const YAML::Node base = root["base"];
    if (base.IsScalar()) {
        if (base.Scalar() != "auto") {
            rd.fail(base, "base must be {xyz: [...], rpy: [...]} or auto, not '" + base.Scalar() + "'");
        }
        robot.base_auto = true;
    } else {
        robot.world_T_base = rd.frame(base, "base", robot.units);
    }

    if (urdf) {
        read_urdf(rd, root, file, &robot);
    } else {
        const YAML::Node joints = root["joints"];
        if (!joints.IsSequence()) {
            rd.fail(joints, "joints must be a list of joint rows");
        }
        if (joints.size() < 1 || joints.size() > 8) {
            rd.fail(joints, "joints: a chain has 1 to 8 joints, this one has " + std::to_string(joints.size()));
        }
        for (size_t i = 0; i < joints.size(); ++i) {
            const YAML::Node row = joints[i];
            const std::string where = "joints[" + std::to_string(i) + "]";
            rd.keys(row, where, {"type", "theta", "d", "a", "alpha"}, {"beta", "limits"});
            JointDesc j;
            j.line = row.Mark().line + 1;
            const std::string type = rd.text(row["type"], where + ".type");
            if (type == "R") {
                j.type = JointType::Revolute;
            } else if (type == "P") {
                j.type = JointType::Prismatic;
            } else {
                rd.fail(row["type"], where + ".type must be R or P, not '" + type + "'");
            }
            j.theta = rd.number(row["theta"], where + ".theta") * robot.units.angle_to_si;
            j.d = rd.number(row["d"], where + ".d") * robot.units.length_to_si;
            j.a = rd.number(row["a"], where + ".a") * robot.units.length_to_si;
            j.alpha = rd.number(row["alpha"], where + ".alpha") * robot.units.angle_to_si;
            if (row["beta"]) {
                if (robot.convention != Convention::DH) {
                    rd.fail(row["beta"], where + ".beta: Hayati's beta is a parameter of convention dh (Eq. 16: "
                                                 "Rz(theta) Tz(d) Tx(a) Rx(alpha) Ry(beta)), not of mdh");
                }
                j.beta = rd.number(row["beta"], where + ".beta") * robot.units.angle_to_si;
            }
            const double scale = (j.type == JointType::Revolute) ? robot.units.angle_to_si : robot.units.length_to_si;
            if (row["limits"]) {
                const YAML::Node lim = row["limits"];
                if (!lim.IsSequence() || lim.size() != 2) {
                    rd.fail(lim, where + ".limits must be [lower, upper]");
                }
                j.lower = rd.number(lim[0], where + ".limits[0]") * scale;
                j.upper = rd.number(lim[1], where + ".limits[1]") * scale;
                if (!(j.lower < j.upper)) {
                    rd.fail(lim, where + ".limits: lower must be below upper");
                }
            } else if (j.type == JointType::Revolute) {
                j.lower = -kDefaultAngleLimit;
                j.upper = kDefaultAngleLimit;
            } else {
                j.lower = -kDefaultLengthLimit * robot.units.length_to_si;
                j.upper = kDefaultLengthLimit * robot.units.length_to_si;
            }
            robot.joints.push_back(j);
        }
    }

    robot.flange_T_tool = rd.frame(root["tool"], "tool", robot.units);

    const std::string measure = rd.text(root["measure"], "measure");
    if (measure == "position") {
        robot.measure = Measure::Position;
    } else if (measure == "axis") {
        robot.measure = Measure::Axis;
    } else if (measure == "pose") {
        robot.measure = Measure::Pose;
    } else {
        rd.fail(root["measure"], "measure must be position, axis or pose, not '" + measure + "'");
    }
    if (root["encoder_noise"]) {
        read_encoder_noise(rd, root["encoder_noise"], &robot);
    }
    return robot;
}

Robot load_robot(const std::string& path) { return parse_robot(read_file(path), path); }

namespace {

void put(std::ostringstream& out, const double v)
{
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g;", v);
    out << buf;
}

void put_frame(std::ostringstream& out, const Eigen::Isometry3d& T)
{
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) {
            put(out, T.matrix()(r, c));
        }
    }
}

std::uint64_t fnv1a(const std::string& text)
{
    std::uint64_t h = 1469598103934665603ULL;
    for (const char ch : text) {
        h ^= static_cast<unsigned char>(ch);
        h *= 1099511628211ULL;
    }
    return h;
}

// A URDF chain's geometry (robot.hpp): no file name, no link names.
std::uint64_t urdf_hash(const Robot& robot)
{
    std::ostringstream out;
    out << "rcal-robot-v1;" << robot.name << ";urdf;" << robot.joint_string() << ";" << robot.G() << ";"
        << (robot.base_auto ? "auto;" : "");
    if (!robot.base_auto) {
        put_frame(out, robot.world_T_base);
    }
    for (const auto& j : robot.joints) {
        put_frame(out, j.origin);
        for (int k = 0; k < 3; ++k) {
            put(out, j.axis[k]);
        }
    }
    put_frame(out, robot.last_T_tip);
    put_frame(out, robot.flange_T_tool);
    return fnv1a(out.str());
}

}  // namespace

std::uint64_t model_hash(const Robot& robot)
{
    std::ostringstream out;
    if (robot.convention == Convention::URDF) {
        return urdf_hash(robot);
    }
    out << "rcal-robot-v1;" << robot.name << ";" << (robot.convention == Convention::DH ? "dh" : "mdh") << ";"
        << robot.joint_string() << ";" << robot.G() << ";" << (robot.base_auto ? "auto;" : "");
    if (!robot.base_auto) {
        put_frame(out, robot.world_T_base);
    }
    for (const auto& j : robot.joints) {
        put(out, j.theta);
        put(out, j.d);
        put(out, j.a);
        put(out, j.alpha);
        if (j.beta != 0.0) {  // a row without beta hashes as before beta existed
            out << "beta=";
            put(out, j.beta);
        }
    }
    put_frame(out, robot.flange_T_tool);
    return fnv1a(out.str());
}

double length_unit_to_si(const std::string& unit)
{
    return unit == "mm" ? 1e-3 : unit == "m" ? 1.0 : 0.0;
}

double angle_unit_to_si(const std::string& unit)
{
    return unit == "deg" ? kRadPerDeg : unit == "rad" ? 1.0 : 0.0;
}

std::string model_hash_text(const std::uint64_t hash)
{
    char buf[24];
    std::snprintf(buf, sizeof(buf), "0x%016llx", static_cast<unsigned long long>(hash));
    return buf;
}

}  // namespace rcal
