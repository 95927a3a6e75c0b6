#include "calibration/calibration_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>
#include <set>
#include <sstream>

#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

namespace {

std::string num(const double v)
{
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g", v);
    return buf;
}

std::string short_num(const double v)
{
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.9g", v);
    return buf;
}

std::string transform_text(const rcal_transform_t& t)
{
    std::string s = "{R: [";
    for (int k = 0; k < 9; ++k) {
        s += (k ? ", " : "") + num(t.R[k]);
    }
    return s + "], p: [" + num(t.p[0]) + ", " + num(t.p[1]) + ", " + num(t.p[2]) + "]}";
}

void put_chain(std::ostringstream& out, const char* key, const rcal_model_t& m)
{
    out << "  " << key << ":\n";
    for (uint32_t i = 0; i <= m.joint_count; ++i) {
        out << "    - " << transform_text(m.link[i]) << "\n";
    }
}

void put_numbers(std::ostringstream& out, const char* key, const std::vector<double>& v)
{
    out << key << ": [";
    for (size_t i = 0; i < v.size(); ++i) {
        out << (i ? ", " : "") << num(v[i]);
    }
    out << "]\n";
}

std::string std_text(const double v) { return std::isnan(v) ? ".nan" : short_num(v); }

[[noreturn]] void fail(const std::string& file, const YAML::Node& n, const std::string& what)
{
    throw InputError(file, n.Mark().line + 1, what);
}

void check_keys(const std::string& file, const YAML::Node& map, const std::string& where,
                const std::vector<std::string>& keys, const std::vector<std::string>& optional = {})
{
    if (!map.IsMap()) {
        fail(file, map, where + " must be a mapping");
    }
    std::set<std::string> seen;
    for (const auto& kv : map) {
        const std::string k = kv.first.Scalar();
        bool known = false;
        for (const auto& want : keys) {
            known = known || want == k;
        }
        for (const auto& may : optional) {
            known = known || may == k;
        }
        if (!known) {
            fail(file, kv.first, "unknown key '" + k + "' in " + where);
        }
        if (!seen.insert(k).second) {
            fail(file, kv.first, "key '" + k + "' repeated in " + where);
        }
    }
    for (const auto& want : keys) {
        if (seen.count(want) == 0) {
            fail(file, map, "missing key '" + want + "' in " + where);
        }
    }
}

std::string text(const std::string& file, const YAML::Node& n, const std::string& field)
{
    if (!n.IsScalar()) {
        fail(file, n, field + " must be a text value");
    }
    return n.Scalar();
}

double number(const std::string& file, const YAML::Node& n, const std::string& field)
{
    if (!n.IsScalar()) {
        fail(file, n, field + " must be a number");
    }
    double v = 0;
    if (!parse_decimal(n.Scalar(), &v)) {
        fail(file, n,
             is_decimal_number(n.Scalar()) || spells_non_finite(n.Scalar())
                 ? field + " must be finite"
                 : field + " must be a number (plain decimal), not '" + n.Scalar() + "'");
    }
    return v;
}

// A standard deviation: a number >= 0, or .nan for one the data could not give.
double deviation(const std::string& file, const YAML::Node& n, const std::string& field)
{
    if (n.IsScalar() && (n.Scalar() == ".nan" || n.Scalar() == ".NaN" || n.Scalar() == ".NAN")) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    const double v = number(file, n, field);
    if (v < 0) {
        fail(file, n, field + " must be >= 0 (or .nan: unknown)");
    }
    return v;
}

rcal_transform_t read_transform(const std::string& file, const YAML::Node& node, const std::string& where)
{
    check_keys(file, node, where, {"R", "p"});
    const YAML::Node R = node["R"];
    const YAML::Node p = node["p"];
    if (!R.IsSequence() || R.size() != 9) {
        fail(file, R, where + ".R must be 9 numbers (row-major rotation)");
    }
    if (!p.IsSequence() || p.size() != 3) {
        fail(file, p, where + ".p must be 3 numbers [m]");
    }
    rcal_transform_t t{};
    for (size_t k = 0; k < 9; ++k) {
        t.R[k] = number(file, R[k], where + ".R");
    }
    for (size_t k = 0; k < 3; ++k) {
        t.p[k] = number(file, p[k], where + ".p");
    }
    return t;
}

std::vector<double> numbers(const std::string& file, const YAML::Node& seq, const std::string& field,
                            const size_t count)
{
    if (!seq.IsSequence() || seq.size() != count) {
        fail(file, seq, field + " must be a list of " + std::to_string(count) + " numbers, one per joint");
    }
    std::vector<double> v(count);
    for (size_t i = 0; i < count; ++i) {
        v[i] = number(file, seq[i], field + "[" + std::to_string(i) + "]");
    }
    return v;
}

rcal_model_t read_chain(const std::string& file, const YAML::Node& seq, const std::string& field,
                        const std::string& joints)
{
    if (!seq.IsSequence()) {
        fail(file, seq, field + " must be a list of transforms");
    }
    if (seq.size() != joints.size() + 1) {
        fail(file, seq,
             field + " must have " + std::to_string(joints.size() + 1) + " transforms for joints " + joints +
                 ", not " + std::to_string(seq.size()));
    }
    rcal_model_t m{};
    m.joint_count = static_cast<uint32_t>(joints.size());
    for (size_t j = 0; j < joints.size(); ++j) {
        m.joint_type[j] = joints[j] == 'R' ? RCAL_JOINT_REVOLUTE : RCAL_JOINT_PRISMATIC;
    }
    for (size_t i = 0; i < seq.size(); ++i) {
        m.link[i] = read_transform(file, seq[i], field + "[" + std::to_string(i) + "]");
    }
    const rcal_status_t s = rcal_model_validate(&m);
    if (s != RCAL_OK) {
        fail(file, seq, field + " is not a valid chain: " + rcal_status_str(s));
    }
    return m;
}

}  // namespace

std::string format_calibration(const Calibration& cal)
{
    std::ostringstream out;
    out << "# rcal calibration file. parameters: identified errors in robot units with their\n"
           "# standard deviations. The record a controller runs (SI: m, rad; R row-major): the\n"
           "# joint limits and the compiled chains in the robot's own frame, link[0] = robot frame\n"
           "# to joint 1 ... link[n] = joint n to tool, calibrated in the nominal link frames;\n"
           "# registration = measurement frame <- robot frame (identity unless the fit registered it).\n";
    out << "format: " << Calibration::kFormat << "\n";
    out << "robot: \"" << cal.robot << "\"\n";
    char hash[24];
    std::snprintf(hash, sizeof(hash), "0x%016llx", static_cast<unsigned long long>(cal.model_hash));
    out << "model_hash: \"" << hash << "\"\n";
    out << "joints: " << cal.joints << "\n";
    out << "task_dim: " << cal.task_dim << "\n";
    out << "approach: " << cal.approach << "\n";
    out << "solver: " << cal.solver << "\n";
    out << "created: \"" << cal.created << "\"\n";
    out << "units: {length: " << cal.length_unit << ", angle: " << cal.angle_unit << "}\n";
    out << "parameters:" << (cal.parameters.empty() ? " []" : "") << "\n";
    for (const auto& p : cal.parameters) {
        out << "  - {name: " << p.name << ", kind: " << p.kind << ", value: " << short_num(p.value)
            << ", std: " << std_text(p.std) << ", unit: " << p.unit << "}\n";
    }
    put_numbers(out, "joint_min", cal.joint_min);
    put_numbers(out, "joint_max", cal.joint_max);
    out << "chain:\n";
    put_chain(out, "nominal", cal.nominal);
    put_chain(out, "calibrated", cal.calibrated);
    out << "registration: " << transform_text(cal.registration) << "\n";
    return out.str();
}

void save_calibration(const std::string& path, const Calibration& cal)
{
    write_file_atomic(path, format_calibration(cal));
}

Calibration parse_calibration(const std::string& text_in, const std::string& file)
{
    YAML::Node root;
    try {
        root = YAML::Load(text_in);
    } catch (const YAML::ParserException& e) {
        throw InputError(file, e.mark.line + 1, "not valid YAML: " + e.msg);
    }
    if (!root.IsMap()) {
        throw InputError(file, 1, "not an rcal calibration file");
    }
    if (root["format"]) {
        const double format = number(file, root["format"], "format");
        if (format == 1) {
            fail(file, root["format"],
                 "calibration file format 1 is no longer read (its chains may be in the measurement frame, and it "
                 "carries no joint limits): fit again to write format " + std::to_string(Calibration::kFormat));
        }
        if (format != Calibration::kFormat) {
            fail(file, root["format"], "format " + short_num(format) + " is not supported (this rcal reads format " +
                                           std::to_string(Calibration::kFormat) + ")");
        }
    }
    check_keys(file, root, "the calibration file",
               {"format", "robot", "model_hash", "joints", "task_dim", "approach", "solver", "created", "units",
                "parameters", "joint_min", "joint_max", "chain", "registration"});
    Calibration cal;
    cal.robot = text(file, root["robot"], "robot");
    const std::string hash = text(file, root["model_hash"], "model_hash");
    char* end = nullptr;
    cal.model_hash = std::strtoull(hash.c_str(), &end, 16);
    if (hash.size() != 18 || hash.rfind("0x", 0) != 0 || end == nullptr || *end != '\0') {
        fail(file, root["model_hash"], "model_hash must be 0x and 16 hex digits");
    }
    cal.joints = text(file, root["joints"], "joints");
    if (cal.joints.empty() || cal.joints.size() > 8 || cal.joints.find_first_not_of("RP") != std::string::npos) {
        fail(file, root["joints"], "joints must be 1 to 8 letters R or P");
    }
    const double g = number(file, root["task_dim"], "task_dim");
    if (g != 3 && g != 5 && g != 6) {
        fail(file, root["task_dim"], "task_dim must be 3, 5 or 6");
    }
    cal.task_dim = static_cast<int>(g);
    cal.approach = text(file, root["approach"], "approach");
    cal.solver = text(file, root["solver"], "solver");
    cal.created = text(file, root["created"], "created");
    const YAML::Node units = root["units"];
    check_keys(file, units, "units", {"length", "angle"});
    cal.length_unit = text(file, units["length"], "units.length");
    cal.angle_unit = text(file, units["angle"], "units.angle");
    const YAML::Node params = root["parameters"];
    if (!params.IsSequence()) {
        fail(file, params, "parameters must be a list");
    }
    for (size_t i = 0; i < params.size(); ++i) {
        const std::string where = "parameters[" + std::to_string(i) + "]";
        check_keys(file, params[i], where, {"name", "kind", "value", "std", "unit"});
        CalibrationParameter p;
        p.name = text(file, params[i]["name"], where + ".name");
        p.kind = text(file, params[i]["kind"], where + ".kind");
        if (p.kind != "rotation" && p.kind != "translation") {
            fail(file, params[i]["kind"], where + ".kind must be rotation or translation");
        }
        p.value = number(file, params[i]["value"], where + ".value");
        p.std = deviation(file, params[i]["std"], where + ".std");
        p.unit = text(file, params[i]["unit"], where + ".unit");
        cal.parameters.push_back(p);
    }
    const YAML::Node chain = root["chain"];
    check_keys(file, chain, "chain", {"nominal", "calibrated"});
    cal.nominal = read_chain(file, chain["nominal"], "chain.nominal", cal.joints);
    cal.calibrated = read_chain(file, chain["calibrated"], "chain.calibrated", cal.joints);
    cal.joint_min = numbers(file, root["joint_min"], "joint_min", cal.joints.size());
    cal.joint_max = numbers(file, root["joint_max"], "joint_max", cal.joints.size());
    for (size_t i = 0; i < cal.joints.size(); ++i) {
        if (!(cal.joint_min[i] < cal.joint_max[i])) {
            fail(file, root["joint_min"][i],
                 "joint_min[" + std::to_string(i) + "] must be below joint_max[" + std::to_string(i) + "]");
        }
    }
    cal.registration = read_transform(file, root["registration"], "registration");
    rcal_model_t probe = cal.nominal;
    probe.link[0] = cal.registration;
    if (rcal_model_validate(&probe) != RCAL_OK) {
        fail(file, root["registration"], "registration is not a valid transform (rotation not orthonormal)");
    }
    return cal;
}

Calibration load_calibration(const std::string& path) { return parse_calibration(read_file(path), path); }

void check_calibration_matches(const Calibration& cal, const Robot& robot, const std::string& cal_file)
{
    const std::uint64_t want = model_hash(robot);
    if (cal.joints != robot.joint_string()) {
        throw InputError(cal_file + ": made for a " + cal.joints + " chain, but " + robot.source + " is " +
                         robot.joint_string());
    }
    if (cal.model_hash != want) {
        throw InputError(cal_file + ": made for robot '" + cal.robot + "' (model hash " + model_hash_text(cal.model_hash) +
                         "), not for " + robot.source + " ('" + robot.name + "', " + model_hash_text(want) + ")");
    }
}

rcal_model_t measurement_chain(const Calibration& cal)
{
    rcal_model_t m = cal.calibrated;
    m.link[0] = to_firmware(from_firmware(cal.registration) * from_firmware(cal.calibrated.link[0]));
    return m;
}

Calibration calibration_for(const Robot& robot, const std::string& solver)
{
    Calibration cal;
    cal.robot = robot.name;
    cal.model_hash = model_hash(robot);
    cal.joints = robot.joint_string();
    cal.task_dim = robot.G();
    for (const JointDesc& j : robot.joints) {
        cal.joint_min.push_back(j.lower);
        cal.joint_max.push_back(j.upper);
    }
    cal.solver = solver;
    cal.created = utc_now();
    cal.length_unit = robot.units.length;
    cal.angle_unit = robot.units.angle;
    cal.nominal = nominal_chain(robot).compile();
    cal.calibrated = cal.nominal;
    return cal;
}

std::string utc_now()
{
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

}  // namespace rcal
