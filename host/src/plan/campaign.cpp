#include "plan/campaign.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>

#include "model/identifiability.hpp"
#include "util/csv.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {

namespace {

/// Derived seeds, so candidates and the working volume are independent draws.
constexpr std::uint64_t kCandidateStream = 0x9a7c1d2b3e4f5061ULL;
constexpr std::uint64_t kWorkingStream = 0x1f2e3d4c5b6a7988ULL;
/// Random configurations drawn per one wanted at most (a box few reach).
constexpr size_t kMaxDrawsPerWanted = 1000;
/// A candidate within this of an existing pose in every joint [rad or m] is that pose.
constexpr double kSamePose = 1e-6;

std::vector<Eigen::VectorXd> joints_of(const Dataset& data)
{
    std::vector<Eigen::VectorXd> out;
    for (const Pose& p : data.poses) {
        out.emplace_back(p.q);
    }
    return out;
}

// Evenly spaced at most count of v.
std::vector<Eigen::VectorXd> evenly(const std::vector<Eigen::VectorXd>& v, const size_t count)
{
    if (v.size() <= count) {
        return v;
    }
    std::vector<Eigen::VectorXd> out;
    for (size_t k = 0; k < count; ++k) {
        out.push_back(v[k * v.size() / count]);
    }
    return out;
}

// Joint values in the robot's units.
Eigen::VectorXd in_robot_units(const Robot& robot, const Eigen::VectorXd& q)
{
    Eigen::VectorXd out = q;
    for (int i = 0; i < robot.joint_count(); ++i) {
        out[i] /= robot.joint_to_si(i);
    }
    return out;
}

}  // namespace

PlanModel plan_model(const Robot& robot, const IdentifyOptions& given)
{
    const IdentifyOptions options = with_encoder_noise(robot, given);  // the fit's rule
    PlanModel m;
    m.model = build_error_model(robot, options.approach, ModelDetail::Parameters);
    if (m.model.params.empty()) {
        throw ComputeError("the " + std::string(approach_name(options.approach)) + " model of " + robot.name +
                           " has no parameter");
    }
    if (options.params.empty()) {
        for (size_t k = 0; k < m.model.params.size(); ++k) {
            m.selected.push_back(static_cast<int>(k));
        }
    } else {
        m.selected = parameter_indices(m.model, options.params, robot.name);
    }
    m.sigma = options.sigma;
    m.eiv = options.errors_in_variables();
    return m;
}

std::vector<Eigen::VectorXd> random_configurations(const Robot& robot, const int count, const std::uint64_t seed,
                                                   const std::optional<Box>& box, size_t* draws)
{
    std::vector<Eigen::VectorXd> out;
    size_t drawn = 0;
    const size_t wanted = static_cast<size_t>(std::max(count, 0));
    std::uint64_t batch_seed = seed;
    while (out.size() < wanted) {
        const int batch = static_cast<int>(std::max<size_t>(wanted - out.size(), 256));
        std::vector<Eigen::VectorXd> qs = sample_configurations(robot, batch, batch_seed);
        batch_seed = splitmix64(batch_seed);
        drawn += qs.size();
        if (box) {
            const std::vector<Eigen::Vector3d> points = tool_points(robot, qs);
            for (size_t k = 0; k < qs.size() && out.size() < wanted; ++k) {
                if (box->contains(points[k])) {
                    out.push_back(qs[k]);
                }
            }
        } else {
            for (size_t k = 0; k < qs.size() && out.size() < wanted; ++k) {
                out.push_back(qs[k]);
            }
        }
        if (out.size() < wanted && drawn >= kMaxDrawsPerWanted * std::max<size_t>(out.size() + 1, 1) &&
            drawn >= 100000) {
            throw UsageError("--box: only " + std::to_string(out.size()) + " of " + std::to_string(drawn) +
                             " random configurations within the joint limits put the tool point in the box; "
                             "widen it or give --candidates");
        }
    }
    if (draws != nullptr) {
        *draws = drawn;
    }
    return out;
}

std::vector<Eigen::VectorXd> load_candidates(const std::string& path, const Robot& robot, std::vector<std::string>* ids,
                                             const std::string& kind)
{
    const CsvTable t = CsvTable::load(path);
    const int n = robot.joint_count();
    std::vector<size_t> qcol;
    for (int i = 0; i < n; ++i) {
        qcol.push_back(t.require("q" + std::to_string(i + 1)));
    }
    for (const std::string& c : t.columns()) {
        const bool known =
            c == "id" || std::any_of(qcol.begin(), qcol.end(), [&](const size_t k) { return t.columns()[k] == c; });
        if (!known) {
            throw InputError(t.file(), t.header_line(),
                             "unknown column '" + c + "' (a " + kind + " file has q1..q" + std::to_string(n) + " of " +
                                 robot.name + " and an optional id)");
        }
    }
    if (t.rows() == 0) {
        throw InputError(t.file(), t.header_line(), "no rows (a " + kind + " file has one configuration a row)");
    }
    const std::optional<size_t> idcol = t.find("id");
    std::map<std::string, int> id_line;
    std::vector<std::string> id_of;
    std::vector<Eigen::VectorXd> out;
    for (size_t r = 0; r < t.rows(); ++r) {
        if (idcol) {
            const std::string id = t.text(r, *idcol);
            if (id.empty()) {
                throw InputError(t.file(), t.line(r), "column 'id': empty (give every candidate an id, or none)");
            }
            const auto [at, fresh] = id_line.emplace(id, t.line(r));
            if (!fresh) {
                throw InputError(t.file(), t.line(r),
                                 "column 'id': '" + id + "' again (first on line " + std::to_string(at->second) + ")");
            }
            id_of.push_back(id);
        }
        Eigen::VectorXd q(n);
        for (int i = 0; i < n; ++i) {
            const JointDesc& j = robot.joints[static_cast<size_t>(i)];
            q[i] = t.number(r, qcol[static_cast<size_t>(i)]) * robot.joint_to_si(i);
            if (q[i] < j.lower || q[i] > j.upper) {
                const double s = robot.joint_to_si(i);
                throw InputError(t.file(), t.line(r),
                                 "column 'q" + std::to_string(i + 1) + "': " + t.text(r, qcol[static_cast<size_t>(i)]) +
                                     " is outside joint " + std::to_string(i + 1) + "'s limits [" +
                                     format_csv_number(j.lower / s, 6) + ", " + format_csv_number(j.upper / s, 6) +
                                     "]");
            }
        }
        out.push_back(q);
    }
    if (ids != nullptr) {
        *ids = id_of;
    }
    return out;
}

std::vector<Eigen::VectorXd> range_normalised(const Robot& robot, const std::vector<Eigen::VectorXd>& configurations)
{
    std::vector<Eigen::VectorXd> out = configurations;
    for (Eigen::VectorXd& q : out) {
        for (int i = 0; i < robot.joint_count(); ++i) {
            const JointDesc& j = robot.joints[static_cast<size_t>(i)];
            q[i] /= (j.upper - j.lower);
        }
    }
    return out;
}

double path_length(const std::vector<Eigen::VectorXd>& points)
{
    double L = 0.0;
    for (size_t k = 1; k < points.size(); ++k) {
        L += (points[k] - points[k - 1]).norm();
    }
    return L;
}

Plan plan_campaign(const Robot& robot, const PlanRequest& request)
{
    if (request.poses < 1) {
        throw UsageError("-n: plan at least 1 pose");
    }
    if (request.box && robot.base_auto) {
        throw UsageError("--box is in the measurement frame, and " + robot.source +
                         " says base: auto (unknown); give the base, or plan without --box");
    }
    Plan plan;
    plan.model = plan_model(robot, request.fit);
    const PlanModel& pm = plan.model;
    const int G = pm.G();
    const Eigen::Index p = pm.parameters();

    // Candidates and the working volume.
    if (!request.candidate_ids.empty() && request.candidate_ids.size() != request.candidates.size()) {
        throw ComputeError("plan: " + std::to_string(request.candidate_ids.size()) + " ids for " +
                           std::to_string(request.candidates.size()) + " candidates");
    }
    std::vector<Eigen::VectorXd> candidates;
    std::vector<std::string> candidate_ids;  // of candidates, when the request has them
    if (!request.candidates.empty()) {
        const std::vector<Eigen::Vector3d> points =
            request.box ? tool_points(robot, request.candidates) : std::vector<Eigen::Vector3d>();
        for (size_t k = 0; k < request.candidates.size(); ++k) {
            if (!request.box || request.box->contains(points[k])) {
                candidates.push_back(request.candidates[k]);
                if (!request.candidate_ids.empty()) {
                    candidate_ids.push_back(request.candidate_ids[k]);
                }
            }
        }
        plan.working = evenly(candidates, static_cast<size_t>(request.validation));
    } else {
        if (request.random_candidates < 1) {
            throw UsageError("--candidates must be >= 1");
        }
        candidates = random_configurations(robot, request.random_candidates, request.seed ^ kCandidateStream,
                                           request.box, &plan.draws);
        plan.working =
            random_configurations(robot, request.validation, request.seed ^ kWorkingStream, request.box, nullptr);
    }
    if (request.existing != nullptr) {
        // A configuration already measured is not planned again.
        std::vector<Eigen::VectorXd> kept;
        std::vector<std::string> kept_ids;
        for (size_t k = 0; k < candidates.size(); ++k) {
            const bool measured = std::any_of(request.existing->poses.begin(), request.existing->poses.end(),
                                              [&](const Pose& e) {
                                                  return (e.q - candidates[k]).cwiseAbs().maxCoeff() <= kSamePose;
                                              });
            if (!measured) {
                kept.push_back(candidates[k]);
                if (!candidate_ids.empty()) {
                    kept_ids.push_back(candidate_ids[k]);
                }
            }
        }
        plan.already_measured = candidates.size() - kept.size();
        candidates = std::move(kept);
        candidate_ids = std::move(kept_ids);
    }
    plan.candidates = candidates.size();
    if (candidates.size() < static_cast<size_t>(request.poses)) {
        throw UsageError("-n " + std::to_string(request.poses) + ": only " + std::to_string(candidates.size()) +
                         " candidates" + (request.box ? " with the tool point in the box" : "") +
                         "; plan fewer poses or give more candidates");
    }
    const size_t rows = static_cast<size_t>(G) * (static_cast<size_t>(request.poses) +
                                                  (request.existing ? request.existing->poses.size() : 0));
    if (rows <= static_cast<size_t>(p)) {
        throw UsageError("-n " + std::to_string(request.poses) + ": " + std::to_string(rows) +
                         " residual rows (G = " + std::to_string(G) + " a pose) cannot identify " +
                         std::to_string(p) + " parameters and their std; plan at least " +
                         std::to_string(static_cast<size_t>(p) / static_cast<size_t>(G) + 1) + " poses");
    }

    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXd R = information_rows(pm, candidates);
    const Eigen::MatrixXd P = position_rows(pm, plan.working);
    const Eigen::MatrixXd A = P.transpose() * P / static_cast<double>(plan.working.size());
    Eigen::MatrixXd M0 = Eigen::MatrixXd::Zero(p, p);
    if (request.existing != nullptr) {
        plan.existing = static_cast<int>(request.existing->poses.size());
        const Eigen::MatrixXd Re = information_rows(pm, joints_of(*request.existing));
        M0.noalias() = Re * Re.transpose();
    }
    SelectOptions so;
    so.poses = request.poses;
    so.criterion = request.criterion;
    so.max_exchanges = request.exchanges_per_pose * request.poses;
    so.min_distance = request.min_joint_distance;
    std::vector<Eigen::VectorXd> in_units;
    if (so.min_distance > 0.0) {
        for (const Eigen::VectorXd& q : candidates) {
            in_units.push_back(in_robot_units(robot, q));
        }
    }
    plan.selection = select_poses(R, G, M0, A, so, in_units);
    plan.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const Eigen::MatrixXd M = information_of(R, G, plan.selection.chosen, M0);
    plan.figures = design_figures(pm, M, A, request.poses + plan.existing);
    if (plan.figures.singular) {
        throw ComputeError("plan: the " + std::to_string(request.poses) +
                           " best poses cannot identify the parameters (the information matrix is singular); check "
                           "--params and the joint limits");
    }

    // The covariance in SI for the prediction: x = delta / unit.
    Eigen::VectorXd unit(p);
    {
        CalibrationProblem units;
        units.model = &pm.model;
        units.selected = pm.selected;
        for (Eigen::Index j = 0; j < p; ++j) {
            unit[j] = units.unit(static_cast<int>(j));
        }
    }
    const Eigen::MatrixXd covariance = unit.asDiagonal() * plan.figures.covariance * unit.asDiagonal();
    plan.predicted = predict_position_error(pm.model, Eigen::VectorXd(), pm.selected, covariance, plan.working);

    std::vector<Eigen::VectorXd> chosen;
    for (const size_t k : plan.selection.chosen) {
        chosen.push_back(candidates[k]);
    }
    const std::vector<Eigen::VectorXd> normalised = range_normalised(robot, chosen);
    plan.tour_length_unordered = path_length(normalised);
    const std::vector<size_t> order = short_tour(normalised);
    std::vector<Eigen::VectorXd> ordered;
    for (const size_t k : order) {
        plan.poses.push_back(chosen[k]);
        plan.candidate_index.push_back(plan.selection.chosen[k]);
        plan.ids.push_back(candidate_ids.empty() ? std::to_string(plan.ids.size() + 1)
                                                 : candidate_ids[plan.selection.chosen[k]]);
        ordered.push_back(normalised[k]);
    }
    plan.tour_length = path_length(ordered);
    return plan;
}

std::vector<CurvePoint> predicted_curve(const Robot& robot, const PlanRequest& request, const std::vector<int>& counts)
{
    std::vector<CurvePoint> out;
    for (const int k : counts) {
        PlanRequest r = request;
        r.poses = k;
        const Plan plan = plan_campaign(robot, r);
        out.push_back({k, plan.predicted.mean, plan.predicted.p95});
    }
    return out;
}

}  // namespace rcal
