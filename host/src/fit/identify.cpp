#include "fit/identify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include <nlohmann/json.hpp>

#include "model/chain.hpp"
#include "util/cli.hpp"
#include "util/enum_names.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {

namespace {

std::string joined(const std::vector<std::string>& names)
{
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) {
        s += (i ? ", " : "") + names[i];
    }
    return s;
}

const std::string& selected_name(const CalibrationProblem& p, const int j)
{
    return p.model->params[static_cast<size_t>(p.selected[static_cast<size_t>(j)])].name;
}

// The joints that hardly move over the calibration poses: a usual reason why some
// parameters cannot be told apart.
std::string joint_spread(const Robot& robot, const Dataset& data, const std::vector<size_t>& poses)
{
    std::string s;
    for (int i = 0; i < robot.joint_count(); ++i) {
        double lo = 0.0;
        double hi = 0.0;
        for (size_t k = 0; k < poses.size(); ++k) {
            const double q = data.poses[poses[k]].q[i];
            lo = k == 0 ? q : std::min(lo, q);
            hi = k == 0 ? q : std::max(hi, q);
        }
        const bool revolute = robot.joints[static_cast<size_t>(i)].type == JointType::Revolute;
        const double span = hi - lo;
        // Under 10 deg, or under 1 % of the robot's length scale for a prismatic joint.
        if (revolute ? span < 10.0 * kRadPerDeg : span < 0.01 * length_scale(robot)) {
            char buf[96];
            std::snprintf(buf, sizeof(buf), "%sjoint %d moves over %.3g %s only", s.empty() ? "" : ", ", i + 1,
                          span / robot.joint_to_si(i), revolute ? robot.units.angle.c_str() : robot.units.length.c_str());
            s += buf;
        }
    }
    return s;
}

}  // namespace

namespace {

const EnumName<Mode> kModes[] = {{Mode::Measuring, "measuring"}, {Mode::Matching, "matching"}};
const EnumName<OutlierMode> kOutlierModes[] = {
    {OutlierMode::Auto, "auto"}, {OutlierMode::Off, "off"}, {OutlierMode::List, "list"}};

}  // namespace

Mode parse_mode(const std::string& text)
{
    if (const auto m = enum_value(kModes, text)) {
        return *m;
    }
    throw UsageError("unknown mode '" + text + "' (" + enum_choices(kModes) + ")");
}

const char* mode_name(const Mode m) { return enum_name(kModes, m); }

SetStatistics set_statistics(const PoseErrors& errors, const Split& split)
{
    SetStatistics s;
    s.calibration = summarize(errors, split.calibration);
    s.control = summarize(errors, split.control);
    s.complete = summarize(errors, split.complete());
    return s;
}

std::vector<int> parameter_indices(const ErrorModel& model, const std::vector<std::string>& names,
                                   const std::string& robot_name)
{
    std::vector<int> out;
    for (const std::string& name : names) {
        const auto it = std::find_if(model.params.begin(), model.params.end(),
                                     [&name](const Parameter& p) { return p.name == name; });
        if (it == model.params.end()) {
            std::vector<std::string> valid;
            for (const Parameter& p : model.params) {
                valid.push_back(p.name);
            }
            throw UsageError("--params: unknown parameter '" + name + "' for the " + approach_name(model.approach) +
                             " model of " + robot_name + "; its parameters: " + joined(valid));
        }
        const int k = static_cast<int>(it - model.params.begin());
        if (std::find(out.begin(), out.end(), k) != out.end()) {
            throw UsageError("--params: parameter '" + name + "' listed twice");
        }
        out.push_back(k);
    }
    std::sort(out.begin(), out.end());
    return out;
}

namespace {

std::string pose_id(const Dataset& data, const size_t k)
{
    return data.poses[k].id.empty() ? std::to_string(k + 1) : data.poses[k].id;
}

// Everything before the solvers for the calibration set id.split.calibration: the
// registration, the model, the parameters, the problem, the nominal statistics.
void prepare(Identification& id, const Robot& robot, const Dataset& data, const IdentifyOptions& options)
{
    Clock::time_point t = Clock::now();
    id.robot = register_robot_base(robot, data, id.split.calibration, options.register_threshold, &id.registration);
    id.stages.registration += since(t);

    t = Clock::now();
    id.model = build_error_model(id.robot, options.approach, ModelDetail::Parameters);
    id.stages.model += since(t);
    if (id.model.params.empty()) {
        throw ComputeError("the " + std::string(approach_name(options.approach)) + " model of " + robot.name +
                           " has no parameter");
    }

    id.initial.clear();
    if (options.params.empty()) {
        for (size_t k = 0; k < id.model.params.size(); ++k) {
            id.initial.push_back(static_cast<int>(k));
        }
    } else {
        id.initial = parameter_indices(id.model, options.params, robot.name);
    }
    const int G = id.model.G;
    const size_t rows = static_cast<size_t>(G) * id.split.calibration.size();
    if (rows <= id.initial.size()) {
        // With no more rows than parameters the residual vanishes whatever the errors
        // are: nothing is left to estimate the noise, so neither the values nor their
        // std mean anything (and with fewer rows the values are not even determined).
        std::vector<std::string> names;
        for (const int k : id.initial) {
            names.push_back(id.model.params[static_cast<size_t>(k)].name);
        }
        throw ComputeError("the data cannot identify the chosen parameters: " +
                           std::to_string(id.split.calibration.size()) + " calibration poses give " +
                           std::to_string(rows) + " residual rows (G = " + std::to_string(G) + " each) for " +
                           std::to_string(id.initial.size()) + " parameters (" + joined(names) + "), " +
                           (rows == id.initial.size() ? "no redundancy to estimate them and their std"
                                                      : "too few to determine them") +
                           "; give at least " + std::to_string(id.initial.size() / static_cast<size_t>(G) + 1) +
                           " calibration poses, or fewer parameters with --params");
    }

    id.narrow_joints = joint_spread(id.robot, data, id.split.calibration);
    CalibrationProblem& p = id.problem;
    p.model = &id.model;
    p.poses = pose_measurements(data, id.split.calibration);
    if (id.instrument == Instrument::LaserTracker) {
        for (size_t k = 0; k < p.poses.size(); ++k) {
            set_position_whitening(p.poses[k], id.tracker.whitening(data.poses[id.split.calibration[k]].position));
        }
    }
    p.selected = id.initial;
    p.delta0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(id.model.params.size()));
    p.sigma = options.sigma;
    p.eiv = id.eiv;
    p.bound_length = options.bound_length;
    p.bound_angle = options.bound_angle;
    std::string why;
    if (!p.validate(&why)) {
        throw UsageError(why);
    }

    t = Clock::now();
    const rcal_model_t before_chain =
        robot.base_auto ? nominal_chain(id.robot).compile() : nominal_chain(robot).compile();
    id.before_errors = compute_pose_errors(before_chain, data);
    id.before = set_statistics(id.before_errors, id.split);
    id.stages.statistics += since(t);
}

// The calibration poses named by --outliers LIST, as data indices.
std::vector<size_t> listed_poses(const Dataset& data, const Split& split, const std::vector<std::string>& ids)
{
    std::vector<size_t> out;
    for (const std::string& want : ids) {
        size_t found = data.poses.size();
        for (size_t k = 0; k < data.poses.size() && found == data.poses.size(); ++k) {
            if (pose_id(data, k) == want) {
                found = k;
            }
        }
        if (found == data.poses.size()) {
            throw UsageError("--outliers: no pose has the id '" + want + "' in " + data.file);
        }
        if (!std::binary_search(split.calibration.begin(), split.calibration.end(), found)) {
            throw UsageError("--outliers: pose " + want + " (" + data.file + ":" + std::to_string(data.poses[found].line) +
                             ") is a control pose; only calibration poses are fitted, so only they can be removed");
        }
        if (std::find(out.begin(), out.end(), found) != out.end()) {
            throw UsageError("--outliers: pose " + want + " listed twice");
        }
        out.push_back(found);
    }
    return out;
}

void remove_from_calibration(Split& split, const std::vector<RemovedPose>& removed)
{
    std::vector<size_t> kept;
    for (const size_t k : split.calibration) {
        if (std::none_of(removed.begin(), removed.end(), [k](const RemovedPose& r) { return r.pose == k; })) {
            kept.push_back(k);
        }
    }
    split.calibration = kept;
}

// run.parameters / run.total at the control poses (IdentifyRun::predicted).
void predict_at_control(const Identification& id, const Dataset& data, IdentifyRun& run)
{
    const Resolution& res = run.fit.resolution;
    if (id.split.control.empty() || !run.fit.meaningful() || !std::isfinite(res.chi2_reduced) ||
        !res.covariance.allFinite()) {
        return;
    }
    std::vector<Eigen::VectorXd> configs;
    configs.reserve(id.split.control.size());
    for (const size_t k : id.split.control) {
        configs.emplace_back(data.poses[k].q);
    }
    run.parameters = predict_position_error(id.model, run.fit.delta, run.selected, res.covariance, configs);
    const double s = std::sqrt(res.chi2_reduced);
    PredictionNoise noise;
    noise.position = s * id.problem.sigma.position;
    if (id.instrument == Instrument::LaserTracker) {
        for (const size_t k : id.split.control) {
            noise.position_covariance.push_back(s * s * id.tracker.covariance(data.poses[k].position));
        }
    }
    if (id.eiv || id.mode == Mode::Matching) {
        const int n = id.model.chain.joint_count();
        noise.joints.resize(n);
        for (int i = 0; i < n; ++i) {
            noise.joints[i] = s * id.problem.joint_sigma(i);
        }
    }
    run.total = predict_position_error(id.model, run.fit.delta, run.selected, res.covariance, configs, noise);
    run.predicted = true;
}

}  // namespace

OutlierPolicy parse_outlier_policy(const std::string& text)
{
    OutlierPolicy p;
    // "auto" and "off" name a mode; anything else (also "list") is a list of pose ids.
    if (const auto m = enum_value(kOutlierModes, text); m && *m != OutlierMode::List) {
        p.mode = *m;
        return p;
    }
    p.mode = OutlierMode::List;
    p.ids = split_comma_list(text, "--outliers (auto, off, or a comma list of pose ids)");
    return p;
}

const char* outlier_mode_name(const OutlierMode m) { return enum_name(kOutlierModes, m); }

IdentifyOptions with_encoder_noise(const Robot& robot, IdentifyOptions options)
{
    if (robot.encoder_noise.revolute > 0.0 && !options.sigma_joint_stated) {
        options.sigma.joint = robot.encoder_noise.revolute;
        options.sigma_joint_stated = true;
    }
    if (robot.encoder_noise.prismatic > 0.0 && !options.sigma_joint_length_stated) {
        options.sigma.joint_length = robot.encoder_noise.prismatic;
        options.sigma_joint_length_stated = true;
    }
    return options;
}

Identification identify(const Robot& robot, const Dataset& data, const IdentifyOptions& given)
{
    const IdentifyOptions options = with_encoder_noise(robot, given);
    if (options.solvers.empty()) {
        throw UsageError("no solver given");
    }
    Identification id;
    id.mode = options.mode;
    id.eiv = options.errors_in_variables();
    id.select = options.select;
    id.select.seed = options.seed;
    id.split = make_split(data, options.control, options.seed);
    id.instrument = options.instrument;
    id.tracker = options.tracker;
    if (std::string why; id.instrument == Instrument::LaserTracker && !id.tracker.validate(&why)) {
        throw UsageError(why);
    }
    const OutlierPolicy& policy = options.outliers;
    id.outliers.mode = policy.mode;
    id.outliers.alpha = policy.test.alpha;
    id.outliers.max_share = policy.max_share;
    if (policy.mode == OutlierMode::List) {
        for (const size_t k : listed_poses(data, id.split, policy.ids)) {
            RemovedPose r;
            r.pose = k;
            r.id = pose_id(data, k);
            r.line = data.poses[k].line;
            r.standardised = r.leverage = r.weight = std::numeric_limits<double>::quiet_NaN();
            id.outliers.removed.push_back(r);
        }
        remove_from_calibration(id.split, id.outliers.removed);
    }
    prepare(id, robot, data, options);
    CalibrationProblem& p = id.problem;

    // The outlier test on a least-squares fit of every calibration pose; a fit the
    // test leaves as it is serves as the primary run when that is a plain Ipopt fit.
    std::optional<FitResult> reuse;
    // The robust solution, where the test removed poses: Ipopt's start without them.
    Eigen::VectorXd warm_start;
    if (policy.mode == OutlierMode::Auto) {
        const Clock::time_point t0 = Clock::now();
        FitOptions fo = options.fit;
        fo.solver = Solver::Ipopt;
        FitResult ls = fit(p, fo);
        const double ls_seconds = since(t0);
        if (!ls.meaningful()) {
            id.outliers.skipped = "the least-squares fit of every calibration pose is not meaningful";
        } else {
            OutlierOptions to = policy.test;
            to.threads = options.fit.threads;
            id.outliers.detection = detect_outliers(p, ls.x, ls.z, to);
            id.outliers.tested = true;
            id.outliers.tested_poses = id.split.calibration;
            for (const size_t j : id.outliers.detection.flagged) {
                const size_t k = id.split.calibration[j];
                const PoseVerdict& v = id.outliers.detection.poses[j];
                id.outliers.removed.push_back({k, pose_id(data, k), data.poses[k].line, v.standardised, v.leverage,
                                               v.weight});
            }
        }
        id.outliers.seconds = since(t0);
        const std::vector<RemovedPose>& removed = id.outliers.removed;
        const double share = static_cast<double>(removed.size()) / static_cast<double>(id.split.calibration.size());
        if (share > policy.max_share) {
            std::string s;
            // Their position errors under the robust fit, which gave them no weight.
            const PoseErrors robust =
                compute_pose_errors(id.model.chain.compile(p.delta(id.outliers.detection.x)), data);
            nlohmann::ordered_json flagged = nlohmann::ordered_json::array();
            for (size_t i = 0; i < removed.size(); ++i) {
                flagged.push_back({{"id", removed[i].id},
                                   {"line", removed[i].line},
                                   {"position_mm", robust.position[removed[i].pose] * 1e3},
                                   {"standardised", removed[i].standardised}});
                char buf[64];
                std::snprintf(buf, sizeof(buf), " (t %.3g)", removed[i].standardised);
                s += (i ? ", " : "") + removed[i].id + " (line " + std::to_string(removed[i].line) + ")" + buf;
            }
            char head[256];
            std::snprintf(head, sizeof(head),
                          "%zu of the %zu calibration poses look like gross errors, more than the %.3g%% the outlier "
                          "test may remove (standardised residual above chi2_%d(%.6g) = %.3g, robust scale %.3g): ",
                          removed.size(), id.split.calibration.size(), policy.max_share * 100.0, id.model.G,
                          1.0 - policy.test.alpha, id.outliers.detection.threshold, id.outliers.detection.scale);
            const nlohmann::ordered_json context = {{"outliers", flagged},
                                                    {"outlier_test",
                                                     {{"mode", "auto"},
                                                      {"tested", true},
                                                      {"tested_poses", id.split.calibration.size()},
                                                      {"alpha", policy.test.alpha},
                                                      {"threshold", id.outliers.detection.threshold},
                                                      {"scale", id.outliers.detection.scale},
                                                      {"max_share", policy.max_share}}}};
            throw ComputeError(std::string(head) + s +
                                   ". Check the data (frame, units, joint order) and the sigmas, or remove poses "
                                   "yourself (--outliers LIST) or fit them all (--outliers off)",
                               context.dump());
        }
        if (!removed.empty()) {
            if (id.outliers.tested) {
                warm_start = p.delta(id.outliers.detection.x);
            }
            remove_from_calibration(id.split, removed);
            prepare(id, robot, data, options);
        } else if (options.solvers[0] == Solver::Ipopt && options.select.mode == SelectMode::Off) {
            ls.seconds = ls_seconds;
            reuse = std::move(ls);
        }
        // The stage is the test's own time; a fit the runs reuse counts there.
        id.stages.outliers = id.outliers.seconds - (reuse ? ls_seconds : 0.0);
    }

    std::vector<int> candidates;
    for (size_t k = 0; k < id.model.params.size(); ++k) {
        candidates.push_back(static_cast<int>(k));
    }
    for (const Solver s : options.solvers) {
        FitOptions fo = options.fit;
        fo.solver = s;
        IdentifyRun run;
        const Clock::time_point t0 = Clock::now();
        double evaluation = 0.0;
        double analysis = 0.0;
        const bool reused = reuse && s == options.solvers[0];
        if (reused) {
            run.fit = std::move(*reuse);
            reuse.reset();
            run.selected = p.selected;
            evaluation = run.fit.evaluation_seconds;
            analysis = run.fit.analysis_seconds;
        } else if (options.select.mode != SelectMode::Off) {
            SelectionResult sel = forward_select(p, candidates, fo, id.select);
            run.fit = std::move(sel.fit);
            run.selected = sel.selected;
            run.added = sel.added;
            run.steps = sel.steps;
            run.stop = sel.stop;
            run.fits = sel.fits;
            evaluation = sel.evaluation_seconds;
            analysis = sel.analysis_seconds;
        } else {
            // Ipopt starts from the robust solution when the outlier test removed poses
            // (close to the answer without them: fewer iterations, the same minimum);
            // the other solvers start from the nominal, as always.
            const bool warm = s == Solver::Ipopt && warm_start.size() == p.delta0.size();
            const Eigen::VectorXd nominal = p.delta0;
            if (warm) {
                p.delta0 = warm_start;
            }
            run.fit = fit(p, fo);
            p.delta0 = nominal;
            run.selected = p.selected;
            evaluation = run.fit.evaluation_seconds;
            analysis = run.fit.analysis_seconds;
        }
        run.seconds = reused ? run.fit.seconds : since(t0);
        id.stages.assembly += evaluation;
        id.stages.analysis += analysis;
        id.stages.solve += std::max(0.0, run.seconds - evaluation - analysis);
        const Clock::time_point ts = Clock::now();
        run.after_errors = compute_pose_errors(id.model.chain.compile(run.fit.delta), data);
        run.after = set_statistics(run.after_errors, id.split);
        predict_at_control(id, data, run);
        id.stages.statistics += since(ts);
        id.runs.push_back(std::move(run));
    }
    return id;
}

std::string meaningless(const Identification& id, const size_t r)
{
    const IdentifyRun& run = id.runs[r];
    const FitResult& f = run.fit;
    if (!f.report.success()) {
        return std::string(solver_name(f.solver)) + " did not converge: " + f.report.message;
    }
    const CalibrationProblem p = id.problem_of(r);
    if (f.resolution.dof <= 0) {
        std::vector<std::string> names;
        for (size_t j = 0; j < run.selected.size(); ++j) {
            names.push_back(selected_name(p, static_cast<int>(j)));
        }
        return "the data cannot identify the chosen parameters: " + std::to_string(f.resolution.rows) +
               " residual rows for " + std::to_string(run.selected.size()) + " parameters (" + joined(names) +
               "), no redundancy to estimate them and their std; add poses or estimate fewer parameters (--params)";
    }
    if (f.resolution.unresolved.empty()) {
        return "";
    }
    std::string s = "the data cannot resolve ";
    for (size_t i = 0; i < f.resolution.unresolved.size(); ++i) {
        const int j = f.resolution.unresolved[i];
        s += (i ? "; " : "") + selected_name(p, j);
        const std::vector<int>& with = f.resolution.partners[i];
        if (with.empty()) {
            s += " (no effect on the measured coordinates)";
            continue;
        }
        s += " (acts like ";
        for (size_t k = 0; k < with.size(); ++k) {
            s += (k ? ", " : "") + selected_name(p, with[k]);
        }
        s += ")";
    }
    char buf[128];
    std::snprintf(buf, sizeof(buf), "; condition number %.3g.", f.resolution.condition);
    s += buf;
    s += " Too few poses, too similar poses, or too small a spread of the joints";
    s += id.narrow_joints.empty() ? "" : " (" + id.narrow_joints + ")";
    s += "; estimate fewer parameters (--params) or add varied poses";
    return s;
}

CalibrationProblem Identification::problem_of(const size_t r) const
{
    CalibrationProblem p = problem;
    p.model = &model;
    if (r < runs.size()) {
        p.selected = runs[r].selected;
    }
    return p;
}

}  // namespace rcal
