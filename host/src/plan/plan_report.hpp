// The shapes of a plan (`rcal plan`): the poses file, the table, the JSON object
// (INTERFACE §4) and the report's data.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/robot.hpp"
#include "plan/campaign.hpp"

namespace rcal {

/// The comment lines of the poses file: what was planned and the figures, with the
/// predicted-error curve when there is one (plan_file.hpp reads the prediction and
/// the curve back).
std::vector<std::string> plan_comments(const Robot& robot, const PlanRequest& request, const Plan& plan,
                                       const std::vector<CurvePoint>& curve = {});

/// The poses file: q1..qn in the robot's units and id ("1".."K" in tour order),
/// with plan_comments as "# " lines.
std::string format_plan_csv(const Robot& robot, const PlanRequest& request, const Plan& plan,
                            const std::vector<CurvePoint>& curve = {});

/// The table `rcal plan` prints.
std::string format_plan(const Robot& robot, const PlanRequest& request, const Plan& plan,
                        const std::vector<CurvePoint>& curve);

/// {"poses", "criterion", "log_det", "condition", "o1", "i_mm2", "candidates",
/// "exchanges", "seconds", "predicted": {"position_mm": {"mean", "p95"}}, "parameters": [{"name", "std", "unit"}],
/// "curve": [{"poses", "position_mm": {"mean", "p95"}}]}.
nlohmann::ordered_json plan_json(const Robot& robot, const PlanRequest& request, const Plan& plan,
                                 const std::vector<CurvePoint>& curve);

/// The report's data (tools/report.py renders it): {"kind": "plan", "robot", "plan":
/// plan_json, "poses": [{"id", "q", "xyz_mm"}], "working_xyz_mm": [[x, y, z], ...]}.
nlohmann::ordered_json plan_report_json(const Robot& robot, const PlanRequest& request, const Plan& plan,
                                        const std::vector<CurvePoint>& curve);

/// --report DIR: creates DIR, writes DIR/report.json (plan_report_json) and renders it
/// (tools/report.py: index.html and the PNGs).
void write_plan_report(const std::string& dir, const Robot& robot, const PlanRequest& request, const Plan& plan,
                       const std::vector<CurvePoint>& curve);

}  // namespace rcal
