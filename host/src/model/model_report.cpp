#include "model/model_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "rcal/rcal.h"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {

namespace {

const char* approach_title(const Approach a)
{
    switch (a) {
    case Approach::EDH:
        return "Extended D&H (Sec. 5)";
    case Approach::Inc:
        return "Incremental (Sec. 6)";
    case Approach::ModInc:
        return "Modified Incremental (Sec. 8)";
    }
    return "";
}

const char* measure_name(const int G) { return G == 3 ? "position" : G == 5 ? "axis" : "pose"; }

// File units per SI unit of a parameter of this kind.
double to_file(const Robot& r, const ParamKind k)
{
    return k == ParamKind::Rotation ? 1.0 / r.units.angle_to_si : 1.0 / r.units.length_to_si;
}

const std::string& unit(const Robot& r, const ParamKind k)
{
    return k == ParamKind::Rotation ? r.units.angle : r.units.length;
}

// The nominal value in the file's units; rounding noise of exact zeros shown as 0.
double file_value(const Robot& r, const Parameter& p)
{
    const double v = p.nominal * to_file(r, p.kind);
    return std::abs(v) < 1e-9 ? 0.0 : v;
}

ParamKind kind_by_name(const ErrorModel& m, const std::string& name)
{
    for (const Parameter& p : m.params) {
        if (p.name == name) {
            return p.kind;
        }
    }
    return ParamKind::Rotation;
}

// The unit of a relation's coefficient: kept-parameter unit per eliminated-parameter
// unit ("deg/mm"), "" when both are the same kind (a pure number).
std::string coefficient_unit(const std::string& kept, const std::string& eliminated)
{
    return kept == eliminated ? "" : kept + "/" + eliminated;
}

// A relation between identification-Jacobian columns (Sec. 9), not between parameter
// values: "J(db2) = 0.179 deg/mm J(dq2) - 0.179 deg/mm J(dq3)" says the tool moves
// under 1 mm of db2 exactly as under 0.179 deg of dq2 together with -0.179 deg of dq3,
// so the data cannot tell them apart. J(x) is the tool motion per unit of x, so each
// coefficient carries kept-unit per eliminated-unit and both sides balance. file units
// true: coefficients in the robot file's units (the table), else SI (rad/m).
std::string relation_text(const Robot& robot, const ErrorModel& m, const Elimination& e, const bool file_units)
{
    if (e.redundant_with.empty()) {
        return "";
    }
    std::string s = "J(" + e.name + ") =";
    for (size_t k = 0; k < e.redundant_with.size(); ++k) {
        const ParamKind kept = kind_by_name(m, e.redundant_with[k]);
        const double c =
            file_units ? e.coefficients[k] * to_file(robot, kept) / to_file(robot, e.kind) : e.coefficients[k];
        const bool first = k == 0;
        s += (c < 0) ? (first ? " -" : " - ") : (first ? " " : " + ");
        const double a = std::abs(c);
        const std::string u = coefficient_unit(file_units ? unit(robot, kept) : (kept == ParamKind::Rotation ? "rad" : "m"),
                                               file_units ? unit(robot, e.kind)
                                                          : (e.kind == ParamKind::Rotation ? "rad" : "m"));
        if (u.empty() && std::abs(a - 1.0) < 1e-9) {
            s += "J(" + e.redundant_with[k] + ")";
            continue;
        }
        s += fmt("%.6g", a) + (u.empty() ? "" : " " + u) + " J(" + e.redundant_with[k] + ")";
    }
    return s;
}

}  // namespace

std::string model_warning(const Robot& robot, const ErrorModel& m)
{
    if (m.deficient.empty()) {
        return "";
    }
    std::string names;
    for (const std::string& d : m.deficient) {
        names += names.empty() ? "" : "; ";
        const auto e = std::find_if(m.eliminated.begin(), m.eliminated.end(),
                                    [&d](const Elimination& x) { return x.name == d; });
        const std::string rel = e == m.eliminated.end() ? "" : relation_text(robot, m, *e, true);
        names += d + (rel.empty() ? " (no effect on the measured coordinates)" : " (" + rel + ")");
    }
    for (const auto& r : m.replaced) {
        names += r.first.empty()
                     ? "; " + r.second + ", not needed in general, is estimated here in their stead"
                     : "; " + r.first + " is confounded here and " + r.second + " is estimated in its place";
    }
    std::ostringstream out;
    out << robot.name << " identifies " << m.params.size() << " of the " << m.N
        << " parameters in this geometry (G = " << m.G << "); not identifiable here: " << names;
    return out.str();
}

std::string format_model_table(const Robot& robot, const ErrorModel& m, const Approach approach,
                               const bool internal_only)
{
    std::ostringstream out;
    out << "robot " << robot.name << " (" << robot.joint_string() << "): " << approach_title(approach)
        << " model, G = " << m.G << " (" << measure_name(m.G) << ")\n";
    out << "N = 4R + 2P + G = 4*" << m.R << " + 2*" << m.P << " + " << m.G << " = " << m.N << " parameters (Eq. 12), ";
    if (m.N_internal == m.N_internal_eq13()) {
        out << "N_i = 4R + 2P - 6 = " << m.N_internal << " internal (Eq. 13)\n";
    } else {
        out << m.N_internal << " internal\n  (Eq. 13's 4R + 2P - 6 = " << m.N_internal_eq13()
            << " assumes independent base and tool motions; for this arm they overlap)\n";
    }
    out << "identifiable: rank " << m.identifiability.rank << " of " << m.params.size() << " over "
        << m.identifiability.configurations << " configurations, condition number "
        << fmt("%.3g", m.identifiability.condition) << "\n";
    if (internal_only) {
        out << "internal parameters only (" << m.N_internal << " of " << m.params.size() << ")\n";
    }
    out << "\n";
    char line[160];
    std::snprintf(line, sizeof(line), "  %3s  %-9s %-12s %-9s %14s %-4s %s\n", "#", "parameter", "kind", "frame",
                  "nominal", "", "class");
    out << line;
    int row = 0;
    for (const Parameter& p : m.params) {
        ++row;
        if (internal_only && p.external) {
            continue;
        }
        std::snprintf(line, sizeof(line), "  %3d  %-9s %-12s %-9s %14.6g %-4s %s\n", row, p.name.c_str(),
                      kind_name(p.kind), p.frame.c_str(), file_value(robot, p), unit(robot, p.kind).c_str(),
                      p.external ? "external" : "internal");
        out << line;
    }
    if (!m.eliminated.empty()) {
        out << "\neliminated (" << m.eliminated.size() << "); J(x) is the tool motion per unit of x (its column of\n"
               "the identification Jacobian), so J(db2) = 0.2 deg/mm J(dq2) says 1 mm of db2 moves the tool as\n"
               "0.2 deg of dq2 does:\n";
        for (const Elimination& e : m.eliminated) {
            const std::string rel = relation_text(robot, m, e, true);
            std::snprintf(line, sizeof(line), "  %-9s %-34s ", e.name.c_str(), e.reason.c_str());
            std::string text = line + rel;
            text.erase(text.find_last_not_of(' ') + 1);
            out << text << "\n";
        }
    }
    if (!m.deficient.empty()) {
        out << "\nnot identifiable in this geometry:";
        for (const std::string& d : m.deficient) {
            out << " " << d;
        }
        out << "\n";
    }
    return out.str();
}

std::string format_model_json(const Robot& robot, const ErrorModel& m, const Approach approach,
                              const bool internal_only)
{
    nlohmann::ordered_json j;
    j["joints"] = robot.joint_string();
    j["R"] = m.R;
    j["P"] = m.P;
    j["G"] = m.G;
    j["N"] = m.N;
    j["internal"] = m.N_internal;
    j["internal_eq13"] = m.N_internal_eq13();
    j["approach"] = approach_name(approach);
    j["robot"] = robot.name;
    j["length_unit"] = robot.units.length;
    j["angle_unit"] = robot.units.angle;
    j["rank"] = m.identifiability.rank;
    j["configurations"] = m.identifiability.configurations;
    j["condition"] = m.identifiability.condition;
    j["parameters"] = nlohmann::ordered_json::array();
    for (const Parameter& p : m.params) {
        if (internal_only && p.external) {
            continue;
        }
        j["parameters"].push_back({{"name", p.name},
                                   {"kind", kind_name(p.kind)},
                                   {"external", p.external},
                                   {"nominal", file_value(robot, p)},
                                   {"unit", unit(robot, p.kind)},
                                   {"frame", p.frame}});
    }
    j["eliminated"] = nlohmann::ordered_json::array();
    for (const Elimination& e : m.eliminated) {
        std::vector<std::string> units;
        for (const std::string& w : e.redundant_with) {
            units.push_back(coefficient_unit(kind_by_name(m, w) == ParamKind::Rotation ? "rad" : "m",
                                             e.kind == ParamKind::Rotation ? "rad" : "m"));
        }
        j["eliminated"].push_back({{"name", e.name},
                                   {"redundant_with", e.redundant_with},
                                   {"coefficients", e.coefficients},
                                   {"coefficient_units", units},
                                   {"relation", relation_text(robot, m, e, true)},
                                   {"reason", e.reason}});
    }
    j["deficient"] = m.deficient;
    j["replaced"] = nlohmann::ordered_json::array();
    for (const auto& r : m.replaced) {
        j["replaced"].push_back({{"name", r.first.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.first)},
                                 {"by", r.second}});
    }
    return j.dump(2) + "\n";
}

Eigen::Isometry3d nominal_tool_pose(const Robot& robot, const Eigen::VectorXd& q_file)
{
    const size_t n = static_cast<size_t>(robot.joint_count());
    const rcal_model_t model = nominal_chain(robot).compile();
    if (rcal_model_validate(&model) != RCAL_OK) {
        throw ComputeError("the compiled chain of " + robot.name + " is invalid");
    }
    rcal_data_t data;
    rcal_data_init(&data, &model);
    const Eigen::VectorXd q = joints_to_si(robot, q_file);
    rcal_real_t qr[RCAL_MAX_JOINTS];
    for (size_t i = 0; i < n; ++i) {
        qr[i] = static_cast<rcal_real_t>(q[static_cast<Eigen::Index>(i)]);
    }
    if (rcal_compute_fk(&model, &data, qr) != RCAL_OK) {
        throw UsageError("joint values must be finite");
    }
    return from_firmware(*rcal_get_tool_pose(&data));
}

std::string format_tool_pose(const Robot& robot, const Eigen::Isometry3d& T, const bool json)
{
    const Eigen::Vector3d p = T.translation() / robot.units.length_to_si;
    const Eigen::Vector3d rpy = matrix_to_rpy(T.linear()) / robot.units.angle_to_si;
    const Eigen::Vector3d z = T.linear().col(2);
    char buf[512];
    if (json) {
        std::snprintf(buf, sizeof(buf),
                      "{\"robot\": \"%s\", \"xyz\": [%.9g, %.9g, %.9g], \"rpy\": [%.9g, %.9g, %.9g], "
                      "\"axis\": [%.9g, %.9g, %.9g], \"length_unit\": \"%s\", \"angle_unit\": \"%s\"}\n",
                      robot.name.c_str(), p.x(), p.y(), p.z(), rpy.x(), rpy.y(), rpy.z(), z.x(), z.y(), z.z(),
                      robot.units.length.c_str(), robot.units.angle.c_str());
        return buf;
    }
    std::string text = "robot " + robot.name + " (" + robot.joint_string() + "), nominal tool pose in G\n";
    std::snprintf(buf, sizeof(buf), "  xyz  [%s]  %12.4f %12.4f %12.4f\n", robot.units.length.c_str(), p.x(),
                  p.y(), p.z());
    text += buf;
    std::snprintf(buf, sizeof(buf), "  rpy  [%s] %12.4f %12.4f %12.4f\n", robot.units.angle.c_str(), rpy.x(),
                  rpy.y(), rpy.z());
    text += buf;
    std::snprintf(buf, sizeof(buf), "  axis        %12.6f %12.6f %12.6f\n", z.x(), z.y(), z.z());
    return text + buf;
}

}  // namespace rcal
