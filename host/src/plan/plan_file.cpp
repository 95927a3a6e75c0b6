#include "plan/plan_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "fit/prediction.hpp"
#include "plan/campaign.hpp"
#include "plan/plan.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

namespace {

using Json = nlohmann::ordered_json;

// The comments plan_comments (plan_report.cpp) writes that are read back.
const std::string kPlanPrefix = "rcal plan: ";
const std::string kForWord = " poses for ";
const std::string kPredictedPrefix = "predicted position error after calibration:";
const std::string kCurvePrefix = "predicted position error against the pose count (poses mean p95, mm):";

// "K mean p95; K mean p95; ..." [mm] -> the curve [m]; false when it does not read.
bool parse_curve(const std::string& text, std::vector<CurvePoint>& curve)
{
    std::istringstream items(text);
    std::string item;
    while (std::getline(items, item, ';')) {
        CurvePoint p;
        char extra = 0;
        if (std::sscanf(item.c_str(), " %d %lf %lf %c", &p.poses, &p.mean, &p.p95, &extra) != 3 || p.poses < 1 ||
            !std::isfinite(p.mean) || !std::isfinite(p.p95) || p.mean < 0.0 || p.p95 < 0.0) {
            return false;
        }
        p.mean *= 1e-3;
        p.p95 *= 1e-3;
        curve.push_back(p);
    }
    return !curve.empty();
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Json mean_p95(const double mean, const double p95)
{
    if (!std::isfinite(mean)) {
        return nullptr;
    }
    return {{"mean", mean * 1e3}, {"p95", p95 * 1e3}};
}

}  // namespace

PlanFile load_plan_file(const std::string& path, const Robot& robot)
{
    PlanFile p;
    p.file = path;
    p.poses = load_candidates(path, robot, &p.ids, "planned-poses");
    std::istringstream text(read_file(path));
    std::string line;
    int number = 0;
    while (std::getline(text, line)) {
        ++number;
        const size_t hash = line.find_first_not_of(" \t");
        if (hash == std::string::npos || line[hash] != '#') {
            continue;
        }
        const size_t start = line.find_first_not_of(" \t", hash + 1);
        const std::string c = start == std::string::npos ? "" : line.substr(start);
        if (c.compare(0, kPlanPrefix.size(), kPlanPrefix) == 0) {
            const size_t at = c.find(kForWord);
            if (at == std::string::npos) {
                continue;
            }
            p.made_for = c.substr(at + kForWord.size());
            const std::string name = p.made_for.substr(0, p.made_for.find(" ("));
            if (name != robot.name) {
                throw InputError(path, number,
                                 "comment 'rcal plan': the poses were planned for robot '" + name + "', not '" +
                                     robot.name + "'");
            }
        } else if (c.compare(0, kPredictedPrefix.size(), kPredictedPrefix) == 0) {
            double mean = 0.0;
            double p95 = 0.0;
            char end = 0;
            const std::string figures = c.substr(kPredictedPrefix.size());
            if (std::sscanf(figures.c_str(), " mean %lf mm, p95 %lf m%c", &mean, &p95, &end) != 3 || end != 'm' ||
                !std::isfinite(mean) || !std::isfinite(p95) || mean < 0.0 || p95 < 0.0) {
                throw InputError(path, number,
                                 "comment '" + kPredictedPrefix + "': '" + figures +
                                     "' is not 'mean X mm, p95 Y mm' with X, Y >= 0");
            }
            p.predicted_mean = mean * 1e-3;
            p.predicted_p95 = p95 * 1e-3;
        } else if (c.compare(0, kCurvePrefix.size(), kCurvePrefix) == 0) {
            const std::string figures = c.substr(kCurvePrefix.size());
            p.curve.clear();
            if (!parse_curve(figures, p.curve)) {
                throw InputError(path, number,
                                 "comment 'predicted position error against the pose count': '" + figures +
                                     "' is not 'K mean p95; K mean p95; ...' with K >= 1, mean, p95 >= 0 (mm)");
            }
        }
    }
    return p;
}

PlanMatch match_plan(const Robot& robot, const PlanFile& plan, const Dataset& data)
{
    PlanMatch m;
    m.measured_at.assign(plan.poses.size(), -1);
    std::vector<char> used(data.poses.size(), 0);
    const int n = robot.joint_count();
    for (size_t k = 0; k < plan.poses.size(); ++k) {
        double best = INFINITY;
        for (size_t d = 0; d < data.poses.size(); ++d) {
            if (used[d] != 0) {
                continue;
            }
            double worst = 0.0;  // the largest joint difference, in tolerances
            for (int i = 0; i < n; ++i) {
                const bool length = robot.joints[static_cast<size_t>(i)].type == JointType::Prismatic;
                const double tol = length ? kPlannedPoseToleranceLength : kPlannedPoseToleranceAngle;
                worst = std::max(worst, std::abs(data.poses[d].q[i] - plan.poses[k][i]) / tol);
            }
            if (worst <= 1.0 && worst < best) {
                best = worst;
                m.measured_at[k] = static_cast<long>(d);
            }
        }
        if (m.measured_at[k] >= 0) {
            used[static_cast<size_t>(m.measured_at[k])] = 1;
            ++m.measured;
        }
    }
    m.unplanned = data.poses.size() - m.measured;
    return m;
}

PlanComparison compare_with_plan(const Robot& robot, const PlanFile& plan, const Identification& id,
                                 const Dataset& data)
{
    PlanComparison c;
    c.plan = plan;
    c.match = match_plan(robot, plan, data);
    std::vector<char> set(data.poses.size(), 'c');
    for (const size_t k : id.split.control) {
        set[k] = 't';
    }
    for (const RemovedPose& r : id.outliers.removed) {
        set[r.pose] = 'o';
    }
    for (size_t k = 0; k < plan.poses.size(); ++k) {
        const long d = c.match.measured_at[k];
        if (d < 0) {
            c.measured_as.emplace_back();
            c.set.emplace_back();
            continue;
        }
        const Pose& p = data.poses[static_cast<size_t>(d)];
        c.measured_as.push_back(p.id.empty() ? std::to_string(d + 1) : p.id);
        const char s = set[static_cast<size_t>(d)];
        c.set.emplace_back(s == 'c' ? "cal" : s == 't' ? "ctl" : "out");
        c.calibrating += s == 'c' ? 1U : 0U;
    }
    c.xyz = tool_points(id.robot, plan.poses);
    const IdentifyRun& run = id.runs.front();
    c.fit_parameters_mean = run.predicted ? run.parameters.mean : kNaN;
    c.fit_parameters_p95 = run.predicted ? run.parameters.p95 : kNaN;
    c.fit_total_mean = run.predicted ? run.total.mean : kNaN;
    c.fit_total_p95 = run.predicted ? run.total.p95 : kNaN;
    std::vector<double> measured;
    for (const size_t k : id.split.control) {
        measured.push_back(run.after_errors.position[k]);
    }
    double sum = 0.0;
    for (const double v : measured) {
        sum += v;
    }
    c.measured_mean = measured.empty() ? kNaN : sum / static_cast<double>(measured.size());
    c.measured_p95 = nearest_rank_p95(measured);
    return c;
}

std::string format_plan_comparison(const PlanComparison& c)
{
    const PlanFile& plan = c.plan;
    std::string s = "\nplan " + plan.file + ": " + std::to_string(plan.poses.size()) + " planned poses, " +
                    std::to_string(c.match.measured) + " measured";
    if (c.match.measured < plan.poses.size()) {
        s += " (missing:";
        size_t shown = 0;
        for (size_t k = 0; k < plan.poses.size(); ++k) {
            if (c.match.measured_at[k] < 0) {
                if (shown++ == 10) {
                    s += " ...";
                    break;
                }
                s += " " + (plan.ids.empty() ? "#" + std::to_string(k + 1) : plan.ids[k]);
            }
        }
        s += ")";
    }
    s += ", " + std::to_string(c.calibrating) + " of them in the calibration set; " +
         std::to_string(c.match.unplanned) + " data poses at no planned pose\n";
    if (!plan.made_for.empty()) {
        s += "  planned for " + plan.made_for + "\n";
    }
    s += "  position error after calibration [mm]          mean       p95\n";
    char buf[256];
    const auto row = [&](const char* what, const double mean, const double p95, const char* where) {
        if (std::isfinite(mean)) {
            std::snprintf(buf, sizeof(buf), "    %-42s %9.4f %9.4f  %s\n", what, mean * 1e3, p95 * 1e3, where);
        } else {
            std::snprintf(buf, sizeof(buf), "    %-42s %9s %9s  %s\n", what, "-", "-", where);
        }
        s += buf;
    };
    row("plan: predicted, the parameters' share", plan.predicted_mean.value_or(kNaN),
        plan.predicted_p95.value_or(kNaN),
        plan.predicted_mean ? "over the plan's working volume" : "(the file has no prediction)");
    const char* at_control = std::isfinite(c.fit_parameters_mean) ? "at the control poses" : "(no control poses)";
    row("fit: predicted, the parameters' share", c.fit_parameters_mean, c.fit_parameters_p95, at_control);
    row("fit: predicted, with the measurement noise", c.fit_total_mean, c.fit_total_p95, at_control);
    row("fit: measured control error", c.measured_mean, c.measured_p95,
        std::isfinite(c.measured_mean) ? "at the control poses" : "(no control poses)");
    return s;
}

Json plan_comparison_json(const PlanComparison& c)
{
    const PlanFile& plan = c.plan;
    Json missing = Json::array();
    Json poses = Json::array();
    for (size_t k = 0; k < plan.poses.size(); ++k) {
        const std::string id = plan.ids.empty() ? "#" + std::to_string(k + 1) : plan.ids[k];
        const bool measured = c.match.measured_at[k] >= 0;
        if (!measured) {
            missing.push_back(id);
        }
        poses.push_back({{"id", id},
                         {"measured_as", measured ? Json(c.measured_as[k]) : Json(nullptr)},
                         {"set", measured ? Json(c.set[k]) : Json(nullptr)},
                         {"xyz_mm", {c.xyz[k].x() * 1e3, c.xyz[k].y() * 1e3, c.xyz[k].z() * 1e3}}});
    }
    Json j;
    j["file"] = plan.file;
    j["made_for"] = plan.made_for;
    j["planned"] = plan.poses.size();
    j["measured"] = c.match.measured;
    j["calibrating"] = c.calibrating;
    j["unplanned"] = c.match.unplanned;
    j["missing"] = missing;
    j["position_mm"] = {
        {"planned", plan.predicted_mean ? mean_p95(*plan.predicted_mean, *plan.predicted_p95) : Json(nullptr)},
        {"fit_parameters", mean_p95(c.fit_parameters_mean, c.fit_parameters_p95)},
        {"fit_total", mean_p95(c.fit_total_mean, c.fit_total_p95)},
        {"measured", mean_p95(c.measured_mean, c.measured_p95)}};
    Json curve = Json::array();
    for (const CurvePoint& cp : plan.curve) {
        curve.push_back({{"poses", cp.poses}, {"position_mm", {{"mean", cp.mean * 1e3}, {"p95", cp.p95 * 1e3}}}});
    }
    j["curve"] = curve;
    j["poses"] = poses;
    return j;
}

}  // namespace rcal
