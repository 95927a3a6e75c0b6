#include "fit/identify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "model/chain.hpp"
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

Identification identify(const Robot& robot, const Dataset& data, const IdentifyOptions& options)
{
    if (options.solvers.empty()) {
        throw UsageError("no solver given");
    }
    Identification id;
    id.mode = options.mode;
    id.eiv = options.eiv.value_or(options.mode == Mode::Matching);
    id.split = make_split(data, options.control, options.seed);

    Clock::time_point t = Clock::now();
    id.robot = register_robot_base(robot, data, id.split.calibration, options.register_threshold, &id.registration);
    id.stages.registration = since(t);

    t = Clock::now();
    id.model = build_error_model(id.robot, options.approach, ModelDetail::Parameters);
    id.stages.model = since(t);
    if (id.model.params.empty()) {
        throw ComputeError("the " + std::string(approach_name(options.approach)) + " model of " + robot.name +
                           " has no parameter");
    }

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
        if (options.select) {
            SelectionResult sel = forward_select(p, candidates, fo, options.min_gain);
            run.fit = std::move(sel.fit);
            run.selected = sel.selected;
            run.added = sel.added;
            run.steps = sel.steps;
            run.fits = sel.fits;
            evaluation = sel.evaluation_seconds;
            analysis = sel.analysis_seconds;
        } else {
            run.fit = fit(p, fo);
            run.selected = p.selected;
            evaluation = run.fit.evaluation_seconds;
            analysis = run.fit.analysis_seconds;
        }
        run.seconds = since(t0);
        id.stages.assembly += evaluation;
        id.stages.analysis += analysis;
        id.stages.solve += std::max(0.0, run.seconds - evaluation - analysis);
        t = Clock::now();
        run.after_errors = compute_pose_errors(id.model.chain.compile(run.fit.delta), data);
        run.after = set_statistics(run.after_errors, id.split);
        id.stages.statistics += since(t);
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
