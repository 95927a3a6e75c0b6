// A planned campaign read back (`rcal fit --plan POSES.csv`, issue 15 "Done when"):
// the poses `rcal plan` wrote and the prediction of its comment header, matched with
// the poses measured, and set beside the fit's own prediction and its measured control
// error, so the fit's output says whether the data met the plan. The fit command
// reads the file before fitting (a bad one: exit 2, nothing else done) and prints the
// shapes below after its own.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "data/dataset.hpp"
#include "fit/identify.hpp"
#include "model/robot.hpp"
#include "plan/campaign.hpp"

namespace rcal {

struct PlanFile {
    std::string file;
    std::vector<Eigen::VectorXd> poses;  ///< [SI], in the file's order
    std::vector<std::string> ids;        ///< the id column (empty without one)
    /// What the plan was made for: the text after "for " of its "# rcal plan: K poses
    /// for ..." comment (robot, model, G, parameters, sigmas); "" without one.
    std::string made_for;
    /// The plan's predicted position error after calibration over its working volume,
    /// the parameters' share [m] (its comment "predicted position error after
    /// calibration: mean X mm, p95 Y mm"); absent when the file has no such comment.
    std::optional<double> predicted_mean;
    std::optional<double> predicted_p95;
    /// The predicted error against the pose count (its comment "predicted position
    /// error against the pose count (poses mean p95, mm): K mean p95; ..." of
    /// `plan --curve`) [m]; empty without one.
    std::vector<CurvePoint> curve;
};

/// Reads a planned-poses file: q1..qn (robot units), an optional id, nothing else, the
/// rules of a candidates file (load_candidates), and its comment header. InputError
/// "FILE:LINE: ..." for a bad row or column, for a "predicted position error after
/// calibration" or "... against the pose count" comment whose figures do not read,
/// and for a plan made for another
/// robot (its "rcal plan: K poses for NAME (...)" comment).
PlanFile load_plan_file(const std::string& path, const Robot& robot);

/// A planned pose counts as measured when a data pose lies within this of it in every
/// joint: 0.1 deg for a revolute joint, 0.1 mm for a prismatic one [rad, m] (the robot
/// stops close to the commanded configuration and the encoders read it).
constexpr double kPlannedPoseToleranceAngle = 1.7453292519943295e-3;
constexpr double kPlannedPoseToleranceLength = 1e-4;

struct PlanMatch {
    /// Per planned pose, the index of the data pose measured there (the nearest within
    /// the tolerance, by the largest joint difference in tolerances; each data pose
    /// used once, the planned poses taken in file order), or -1.
    std::vector<long> measured_at;
    size_t measured = 0;   ///< planned poses measured
    size_t unplanned = 0;  ///< data poses at no planned pose
};

/// Matches the plan's poses with the data's by joint values (the tolerances above).
PlanMatch match_plan(const Robot& robot, const PlanFile& plan, const Dataset& data);

/// The plan beside a fit of the data (run 0, the primary).
struct PlanComparison {
    PlanFile plan;
    PlanMatch match;
    /// Per planned pose: the data pose's id (its 1-based row number without an id
    /// column, as report.json names poses), "" when missing; and its set: "cal",
    /// "ctl", "out" (a removed outlier) or "".
    std::vector<std::string> measured_as;
    std::vector<std::string> set;
    size_t calibrating = 0;  ///< planned poses measured in the calibration set (not removed)
    /// Per planned pose, the nominal tool point in the fit's measurement frame [m]
    /// (id.robot, registered where it was), to draw beside the measured points.
    std::vector<Eigen::Vector3d> xyz;
    /// The fit's prediction at its control poses (IdentifyRun::parameters, ::total)
    /// and the control error measured there (mean and nearest-rank 95th percentile)
    /// [m]; NaN without control poses.
    double fit_parameters_mean = 0.0;
    double fit_parameters_p95 = 0.0;
    double fit_total_mean = 0.0;
    double fit_total_p95 = 0.0;
    double measured_mean = 0.0;
    double measured_p95 = 0.0;
};

/// The comparison of plan with the fit id of data.
PlanComparison compare_with_plan(const Robot& robot, const PlanFile& plan, const Identification& id,
                                 const Dataset& data);

/// The lines `rcal fit --plan` prints after its table: planned, measured, missing
/// (ids), calibrating, unplanned; then the position error after calibration [mm], mean
/// and p95: the plan's prediction, the fit's (the parameters' share and with the
/// measurement's noise) and the measured control error.
std::string format_plan_comparison(const PlanComparison& c);

/// The same as JSON (INTERFACE §4 "plan"): {"file", "made_for", "planned", "measured",
/// "calibrating", "unplanned", "missing": [ids], "position_mm": {"planned":
/// {"mean", "p95"} or null, "fit_parameters", "fit_total", "measured": {"mean", "p95"}
/// or null}, "curve": [{"poses", "position_mm": {"mean", "p95"}}] (the plan's; empty
/// without), "poses": [{"id", "measured_as": id or null, "set": "cal"|"ctl"|"out"|null,
/// "xyz_mm": [x, y, z]}]}.
nlohmann::ordered_json plan_comparison_json(const PlanComparison& c);

}  // namespace rcal
