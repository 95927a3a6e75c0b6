// What `rcal plan` does between reading its files and printing: the fit's model and
// weights (IdentifyOptions, the same defaults as `rcal fit`), the candidates (random
// within the joint limits, or the user's own), the working volume the prediction is
// over, the selection of plan.hpp, the figures and the tour. The command, the tests
// and the benchmark share it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "data/dataset.hpp"
#include "fit/identify.hpp"
#include "fit/prediction.hpp"
#include "model/robot.hpp"
#include "plan/plan.hpp"

namespace rcal {

struct PlanRequest {
    /// The model options of the fit (approach, params, mode, eiv, sigmas); the rest
    /// is unused here.
    IdentifyOptions fit;
    int poses = 0;                      ///< K
    Criterion criterion = Criterion::D;
    /// Random candidates within the joint limits (and the box) when none are given.
    int random_candidates = 5000;
    /// The user's candidates [SI], with the line each came from (messages); empty =
    /// random ones.
    std::vector<Eigen::VectorXd> candidates;
    /// Their ids (the candidates file's id column), written to the planned poses' id
    /// column; empty: the planned poses are numbered 1..K.
    std::vector<std::string> candidate_ids;
    std::optional<Box> box;             ///< measurement frame [m]; needs a known base
    /// No two planned poses closer than this in every joint (the largest joint
    /// difference in the robot's units, deg or mm); 0: no constraint.
    double min_joint_distance = 0.0;
    const Dataset* existing = nullptr;  ///< poses already measured (their information counts)
    std::uint64_t seed = 1;
    /// Random configurations of the working volume (within the limits and the box)
    /// the I criterion and the prediction average over; with user candidates, the
    /// candidates themselves are the working volume (at most this many, evenly taken).
    int validation = 300;
    /// Exchange steps at most, per pose planned.
    int exchanges_per_pose = 10;
};

/// The planned campaign.
struct Plan {
    PlanModel model;
    std::vector<Eigen::VectorXd> poses;     ///< the chosen configurations [SI], in tour order
    std::vector<size_t> candidate_index;    ///< of each, into the candidates
    /// Of each, its id: the candidate's (request.candidate_ids) or its place in the tour
    /// ("1".."K").
    std::vector<std::string> ids;
    size_t candidates = 0;                  ///< candidates considered
    /// Candidates left out as they are existing poses (within 1e-6 rad or m in every
    /// joint): a configuration already measured is not planned again.
    size_t already_measured = 0;
    size_t draws = 0;                       ///< random configurations drawn to find them (box)
    std::vector<Eigen::VectorXd> working;   ///< the working volume's configurations [SI]
    DesignFigures figures;                  ///< of the plan (with the existing poses)
    /// The position error a fit of these poses (with the existing ones) is predicted
    /// to leave over the working volume: the covariance M^-1 carried to the tool point
    /// (fit/prediction.hpp), the parameters' part alone.
    PositionPrediction predicted;
    Selection selection;
    int existing = 0;                       ///< poses of --existing
    double seconds = 0.0;                   ///< the selection's wall time
    /// Length of the tour in joint space, each joint's range counted as 1 (the
    /// distance short_tour shortens), and the same in the order chosen.
    double tour_length = 0.0;
    double tour_length_unordered = 0.0;
};

/// The fit's model for robot with these options: the error model, the parameters
/// (UsageError naming an unknown one), sigmas and errors in variables as `rcal fit`
/// takes them.
PlanModel plan_model(const Robot& robot, const IdentifyOptions& options);

/// Random configurations [SI] within the joint limits whose nominal tool point lies
/// in box (when given): count of them, deterministic per seed; *draws counts the
/// configurations drawn. UsageError when the box is so small that not one in a
/// thousand draws lands in it.
std::vector<Eigen::VectorXd> random_configurations(const Robot& robot, int count, std::uint64_t seed,
                                                   const std::optional<Box>& box, size_t* draws = nullptr);

/// Plans request.poses poses (see the file comment). Throws UsageError for requests
/// that cannot be met (more poses than candidates, a box without a known base, a box
/// no candidate reaches) and ComputeError when the poses cannot identify the
/// parameters (naming the counts).
Plan plan_campaign(const Robot& robot, const PlanRequest& request);

/// One point of the predicted-error curve.
struct CurvePoint {
    int poses = 0;
    double mean = 0.0;  ///< predicted mean position error [m]
    double p95 = 0.0;   ///< its 95th percentile [m]
};

/// The prediction of a plan of each pose count in counts (the request otherwise the
/// same): what a campaign of K planned poses is predicted to reach, to choose K.
std::vector<CurvePoint> predicted_curve(const Robot& robot, const PlanRequest& request, const std::vector<int>& counts);

/// Reads a candidates file: q1..qn (robot units), optional id, nothing else; each
/// configuration within the joint limits, each id non-empty and unique. InputError
/// "FILE:LINE: ..." otherwise. *ids gets the ids (empty without an id column). kind
/// names the file in the messages ("a candidates file has q1..qn ...").
std::vector<Eigen::VectorXd> load_candidates(const std::string& path, const Robot& robot,
                                             std::vector<std::string>* ids = nullptr,
                                             const std::string& kind = "candidates");

/// The configurations [SI] with each joint's range scaled to 1 (short_tour's points).
std::vector<Eigen::VectorXd> range_normalised(const Robot& robot, const std::vector<Eigen::VectorXd>& configurations);

/// The length of the open path through the points in their order (Euclidean).
double path_length(const std::vector<Eigen::VectorXd>& points);

}  // namespace rcal
