// rcal model: the MCPC error-parameter set of a robot description by one of the three
// approaches of the reference chapter (Sec. 4-10), with the eliminated candidates and
// the external/internal split (INTERFACE §3-4).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "command.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {
namespace {

const char* const kUsage = "rcal model ROBOT.yaml [--approach edh|inc|modinc] [--internal] [--json]";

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

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = {
        {"approach", true, "edh | inc | modinc (default modinc)"},
        {"internal", false, "list only the internal parameters (Eq. 13)"},
        {"json", false, "print one JSON object instead of the table"},
    };
    const Args args("model", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Prints the minimal, complete, parametrically continuous error-parameter set of\n"
            "the robot (N = 4R + 2P + G, Eq. 11-12; G from `measure`) by the chosen approach:\n"
            "edh (Extended D&H, Sec. 5), inc (Incremental, Sec. 6) or modinc (Modified\n"
            "Incremental with explicit joint offsets, Sec. 8). Each parameter has its kind,\n"
            "frame, nominal value (robot units) and class (external / internal, Eq. 13). The\n"
            "candidates eliminated as redundant (Sec. 9) are listed with the relation of their\n"
            "identification-Jacobian columns to the kept ones (Table 2's relations): J(db2) =\n"
            "0.2 deg/mm J(dq2) says 1 mm of db2 moves the tool as 0.2 deg of dq2 does. Minimality is\n"
            "proved numerically: a rank-revealing QR of the identification Jacobian over 96\n"
            "deterministic configurations within the joint limits; the condition number shown\n"
            "is that of the column-normalised Jacobian. --internal lists only the parameters\n"
            "that are not in the span of a rigid motion of the base or of the tool.\n"
            "If this particular geometry cannot identify the complete model (e.g. G = 3 with the\n"
            "tool point on the last joint axis), the model printed is the identifiable part,\n"
            "and a warning on stderr names the parameters lost; the exit code is still 0 (fit\n"
            "refuses such parameters).",
            specs);
        return 0;
    }
    args.expect_positional(1, 1, kUsage);
    const Robot robot = load_robot(args.positional()[0]);
    const Approach approach = parse_approach(args.value_or("approach", "modinc"));
    const bool internal_only = args.flag("internal");
    const ErrorModel m = build_error_model(robot, approach);

    if (!m.deficient.empty()) {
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
        std::cerr << "rcal: warning: " << robot.name << " identifies " << m.params.size() << " of the " << m.N
                  << " parameters in this geometry (G = " << m.G << "); not identifiable here: " << names << "\n";
    }

    if (args.flag("json")) {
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
        std::cout << j.dump(2) << "\n";
        return 0;
    }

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
    std::cout << out.str();
    return 0;
}

const RegisterCommand reg("model", run);

}  // namespace
}  // namespace rcal
