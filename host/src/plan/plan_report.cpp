#include "plan/plan_report.hpp"

#include <cmath>
#include <cstdio>

#include "util/csv.hpp"
#include "util/format.hpp"
#include "util/io.hpp"
#include "util/report_dir.hpp"

namespace rcal {

namespace {

using Json = nlohmann::ordered_json;

Json finite_or_null(const double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// A parameter's std in the robot file's units, and the unit.
double std_in_file_units(const Robot& robot, const Parameter& p, const double si)
{
    return si / (p.kind == ParamKind::Rotation ? robot.units.angle_to_si : robot.units.length_to_si);
}
const std::string& file_unit(const Robot& robot, const Parameter& p)
{
    return p.kind == ParamKind::Rotation ? robot.units.angle : robot.units.length;
}

std::string candidates_text(const PlanRequest& request, const Plan& plan)
{
    std::string s = std::to_string(plan.candidates) +
                     (request.candidates.empty() ? " random candidates within the joint limits" : " given candidates");
    if (request.box) {
        s += request.candidates.empty() ? " and the box (" + std::to_string(plan.draws) + " drawn)" : " in the box";
    }
    return s;
}

std::string model_text(const Robot& robot, const Plan& plan)
{
    const PlanModel& m = plan.model;
    char buf[256];
    std::snprintf(buf, sizeof(buf), "%s model, G = %d, %d parameters, sigmas %.4g mm, %.4g deg, joints %.4g deg%s",
                  approach_name(m.model.approach), m.G(), m.parameters(), m.sigma.position * 1e3,
                  m.sigma.angle / kRadPerDeg, m.sigma.joint / kRadPerDeg, m.eiv ? ", errors in variables" : "");
    return robot.name + " (" + robot.joint_string() + "): " + buf;
}

}  // namespace

std::vector<std::string> plan_comments(const Robot& robot, const PlanRequest& request, const Plan& plan,
                                       const std::vector<CurvePoint>& curve)
{
    const DesignFigures& f = plan.figures;
    std::vector<std::string> c;
    c.push_back("rcal plan: " + std::to_string(request.poses) + " poses for " + model_text(robot, plan));
    c.push_back(std::string("criterion ") + criterion_name(request.criterion) + " from " +
                candidates_text(request, plan) + ", seed " + std::to_string(request.seed) +
                (plan.existing > 0 ? ", after " + std::to_string(plan.existing) + " existing poses" : ""));
    char buf[256];
    std::snprintf(buf, sizeof(buf), "log det %.6g, condition number %.4g, O1 %.4g, mean position variance %.4g mm^2",
                  f.log_det, f.condition, f.o1, f.i_value * 1e6);
    c.push_back(buf);
    std::snprintf(buf, sizeof(buf), "predicted position error after calibration: mean %.4f mm, p95 %.4f mm",
                  plan.predicted.mean * 1e3, plan.predicted.p95 * 1e3);
    c.push_back(buf);
    if (!curve.empty()) {
        std::string line = "predicted position error against the pose count (poses mean p95, mm):";
        for (size_t k = 0; k < curve.size(); ++k) {
            std::snprintf(buf, sizeof(buf), "%s %d %.4f %.4f", k == 0 ? "" : ";", curve[k].poses, curve[k].mean * 1e3,
                          curve[k].p95 * 1e3);
            line += buf;
        }
        c.push_back(line);
    }
    c.push_back("joint values in " + robot.units.angle + " / " + robot.units.length +
                ", in the order of a short tour (nearest neighbour + 2-opt)");
    return c;
}

std::string format_plan_csv(const Robot& robot, const PlanRequest& request, const Plan& plan,
                            const std::vector<CurvePoint>& curve)
{
    std::vector<std::string> columns;
    for (int i = 0; i < robot.joint_count(); ++i) {
        columns.push_back("q" + std::to_string(i + 1));
    }
    columns.push_back("id");
    std::vector<std::vector<std::string>> rows;
    for (size_t k = 0; k < plan.poses.size(); ++k) {
        std::vector<std::string> row;
        for (int i = 0; i < robot.joint_count(); ++i) {
            row.push_back(format_csv_number(plan.poses[k][i] / robot.joint_to_si(i), 12));
        }
        row.push_back(plan.ids[k]);
        rows.push_back(row);
    }
    return format_csv_cells(columns, rows, plan_comments(robot, request, plan, curve));
}

std::string format_plan(const Robot& robot, const PlanRequest& request, const Plan& plan,
                        const std::vector<CurvePoint>& curve)
{
    const DesignFigures& f = plan.figures;
    std::string out = "robot " + model_text(robot, plan) + "\n";
    char buf[512];
    std::snprintf(buf, sizeof(buf), "plan: %d poses, %s-optimal, from %s; greedy + %d exchanges%s, %.3f s\n",
                  request.poses, criterion_name(request.criterion), candidates_text(request, plan).c_str(),
                  plan.selection.exchanges, plan.selection.converged ? "" : " (stopped at the cap)", plan.seconds);
    out += buf;
    if (plan.existing > 0) {
        out += "  on top of " + std::to_string(plan.existing) + " existing poses" +
               (plan.already_measured > 0
                    ? " (" + std::to_string(plan.already_measured) + " candidates are existing poses: left out)"
                    : "") +
               "\n";
    }
    std::snprintf(buf, sizeof(buf),
                  "  log det M = %.6g   condition number %.4g   O1 = %.4g   mean position variance (I) = %.4g mm^2\n",
                  f.log_det, f.condition, f.o1, f.i_value * 1e6);
    out += buf;
    std::snprintf(buf, sizeof(buf), "  tour: %.3f in joint space (each joint's range = 1), %.3f in the order chosen\n",
                  plan.tour_length, plan.tour_length_unordered);
    out += buf;
    std::snprintf(buf, sizeof(buf),
                  "predicted position error after calibration over the working volume (%zu configurations): "
                  "mean %.4f mm, p95 %.4f mm\n",
                  plan.working.size(), plan.predicted.mean * 1e3, plan.predicted.p95 * 1e3);
    out += buf;
    out += "predicted parameter std (the fit's covariance at these poses, the sigmas above):\n";
    std::snprintf(buf, sizeof(buf), "  %3s  %-10s %12s  %s\n", "#", "parameter", "std", "unit");
    out += buf;
    for (Eigen::Index j = 0; j < plan.model.parameters(); ++j) {
        const Parameter& p = plan.model.model.params[static_cast<size_t>(plan.model.selected[static_cast<size_t>(j)])];
        std::snprintf(buf, sizeof(buf), "  %3d  %-10s %12.4g  %s\n", static_cast<int>(j + 1), p.name.c_str(),
                      std_in_file_units(robot, p, f.param_std[j]), file_unit(robot, p).c_str());
        out += buf;
    }
    if (!curve.empty()) {
        out += "predicted position error against the pose count (mm):\n    poses      mean       p95\n";
        for (const CurvePoint& c : curve) {
            std::snprintf(buf, sizeof(buf), "  %7d  %8.4f  %8.4f\n", c.poses, c.mean * 1e3, c.p95 * 1e3);
            out += buf;
        }
    }
    return out;
}

Json plan_json(const Robot& robot, const PlanRequest& request, const Plan& plan, const std::vector<CurvePoint>& curve)
{
    const DesignFigures& f = plan.figures;
    Json j;
    j["poses"] = request.poses;
    j["criterion"] = criterion_name(request.criterion);
    j["log_det"] = finite_or_null(f.log_det);
    j["condition"] = finite_or_null(f.condition);
    j["o1"] = finite_or_null(f.o1);
    j["i_mm2"] = finite_or_null(f.i_value * 1e6);
    j["candidates"] = plan.candidates;
    j["existing"] = plan.existing;
    j["already_measured"] = plan.already_measured;
    j["exchanges"] = plan.selection.exchanges;
    j["seconds"] = plan.seconds;
    j["predicted"] = {{"position_mm", {{"mean", plan.predicted.mean * 1e3}, {"p95", plan.predicted.p95 * 1e3}}}};
    Json params = Json::array();
    for (Eigen::Index k = 0; k < plan.model.parameters(); ++k) {
        const Parameter& p = plan.model.model.params[static_cast<size_t>(plan.model.selected[static_cast<size_t>(k)])];
        params.push_back(
            {{"name", p.name}, {"std", finite_or_null(std_in_file_units(robot, p, f.param_std[k]))}, {"unit", file_unit(robot, p)}});
    }
    j["parameters"] = params;
    Json c = Json::array();
    for (const CurvePoint& cp : curve) {
        c.push_back({{"poses", cp.poses}, {"position_mm", {{"mean", cp.mean * 1e3}, {"p95", cp.p95 * 1e3}}}});
    }
    j["curve"] = c;
    return j;
}

Json plan_report_json(const Robot& robot, const PlanRequest& request, const Plan& plan,
                      const std::vector<CurvePoint>& curve)
{
    Json j;
    j["kind"] = "plan";
    j["robot"] = robot.name;
    j["plan"] = plan_json(robot, request, plan, curve);
    Json poses = Json::array();
    const std::vector<Eigen::Vector3d> xyz = tool_points(robot, plan.poses);
    const double to_mm = 1e3;
    for (size_t k = 0; k < plan.poses.size(); ++k) {
        Json q = Json::array();
        for (int i = 0; i < robot.joint_count(); ++i) {
            q.push_back(plan.poses[k][i] / robot.joint_to_si(i));
        }
        poses.push_back({{"id", plan.ids[k]},
                         {"q", q},
                         {"xyz_mm", {xyz[k].x() * to_mm, xyz[k].y() * to_mm, xyz[k].z() * to_mm}}});
    }
    j["poses"] = poses;
    Json working = Json::array();
    for (const Eigen::Vector3d& w : tool_points(robot, plan.working)) {
        working.push_back({w.x() * to_mm, w.y() * to_mm, w.z() * to_mm});
    }
    j["working_xyz_mm"] = working;
    return j;
}

void write_plan_report(const std::string& dir, const Robot& robot, const PlanRequest& request, const Plan& plan,
                       const std::vector<CurvePoint>& curve)
{
    make_report_directory(dir);
    write_file_atomic(dir + "/report.json", plan_report_json(robot, request, plan, curve).dump(1) + "\n");
    render_report(dir);
}

}  // namespace rcal
