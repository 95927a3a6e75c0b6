#include "fit/fit_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <memory>
#include <sstream>

#include "fit/statistics.hpp"
#include "model/geometry.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/io.hpp"
#include "util/report_dir.hpp"

namespace rcal {

namespace {

using Json = nlohmann::ordered_json;

// The robot file's units per SI unit of a parameter, and the unit's name.
double to_file(const Robot& r, const ParamKind k)
{
    return k == ParamKind::Rotation ? 1.0 / r.units.angle_to_si : 1.0 / r.units.length_to_si;
}
const std::string& unit_of(const Robot& r, const ParamKind k)
{
    return k == ParamKind::Rotation ? r.units.angle : r.units.length;
}

Json block(const Statistics& s, const bool null_if_empty)
{
    if (null_if_empty && s.poses == 0) {
        return nullptr;
    }
    return statistics_json(s);
}

Json sets_json(const SetStatistics& s, const bool null_if_empty = false)
{
    return {{"calibration", block(s.calibration, null_if_empty)},
            {"control", block(s.control, null_if_empty)},
            {"complete", block(s.complete, null_if_empty)}};
}

Json number(const double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json parameters_json(const Identification& id, const Robot& robot, const size_t r, const Truth* truth)
{
    Json out = Json::array();
    const IdentifyRun& run = id.runs[r];
    for (size_t j = 0; j < run.selected.size(); ++j) {
        const Parameter& p = id.model.params[static_cast<size_t>(run.selected[j])];
        const double f = to_file(robot, p.kind);
        Json e = {{"name", p.name},
                  {"kind", kind_name(p.kind)},
                  {"value", run.fit.delta[run.selected[j]] * f},
                  {"std", number(run.fit.resolution.std[static_cast<Eigen::Index>(j)] * f)},
                  {"unit", unit_of(robot, p.kind)},
                  {"at_bound", run.fit.at_its_bound(static_cast<int>(j))}};
        if (truth != nullptr) {
            const double* t = truth->find(p.name);
            e["truth"] = t != nullptr ? Json(*t) : Json(0.0);
        }
        out.push_back(e);
    }
    return out;
}

std::vector<std::string> names_of(const Identification& id, const std::vector<int>& idx)
{
    std::vector<std::string> out;
    for (const int k : idx) {
        out.push_back(id.model.params[static_cast<size_t>(k)].name);
    }
    return out;
}

std::vector<std::string> selected_names(const Identification& id, const size_t r, const std::vector<int>& positions)
{
    std::vector<std::string> out;
    for (const int j : positions) {
        out.push_back(id.model.params[static_cast<size_t>(id.runs[r].selected[static_cast<size_t>(j)])].name);
    }
    return out;
}

std::string run_label(const Identification& id, const size_t r, const bool select)
{
    return std::string(solver_name(id.runs[r].fit.solver)) + (select ? "+select" : "");
}

double rms_joint_correction_deg(const Identification& id, const size_t r)
{
    const Eigen::VectorXd& z = id.runs[r].fit.z;
    const int n = id.model.chain.joint_count();
    double sum = 0.0;
    int count = 0;
    for (Eigen::Index i = 0; i < z.size(); ++i) {
        const int joint = static_cast<int>(i % n);
        if (id.model.chain.joint_types[static_cast<size_t>(joint)] == JointType::Revolute) {
            const double dq = z[i] * id.problem.joint_sigma(joint);
            sum += dq * dq;
            ++count;
        }
    }
    return count > 0 ? std::sqrt(sum / count) / kRadPerDeg : 0.0;
}

Json stages_json(const StageTimes& s, const double load, const double output)
{
    return {{"load", load},          {"registration", s.registration}, {"model", s.model},
            {"assembly", s.assembly}, {"solve", s.solve},              {"analysis", s.analysis},
            {"statistics", s.statistics}, {"outliers", s.outliers}, {"output", output}};
}

// The removed outliers (INTERFACE §4 "outliers"): id, line, residual.
Json outliers_json(const Identification& id)
{
    Json removed = Json::array();
    for (const RemovedPose& r : id.outliers.removed) {
        removed.push_back({{"id", r.id},
                           {"line", r.line},
                           {"position_mm", id.runs[0].after_errors.position[r.pose] * 1e3},
                           {"standardised", number(r.standardised)},
                           {"leverage", number(r.leverage)},
                           {"weight", number(r.weight)}});
    }
    return removed;
}

// The test's rule and figures (INTERFACE §4 "outlier_test").
Json outlier_test_json(const Identification& id)
{
    const OutlierReport& o = id.outliers;
    const bool automatic = o.mode == OutlierMode::Auto;
    return {{"mode", outlier_mode_name(o.mode)},
            {"tested", o.tested},
            {"skipped", o.skipped.empty() ? Json(nullptr) : Json(o.skipped)},
            {"tested_poses", o.tested ? o.tested_poses.size() : size_t{0}},
            {"alpha", automatic ? Json(o.alpha) : Json(nullptr)},
            {"threshold", o.tested ? number(o.detection.threshold) : Json(nullptr)},
            {"scale", o.tested ? number(o.detection.scale) : Json(nullptr)},
            {"rounds", o.detection.rounds},
            {"max_share", automatic ? Json(o.max_share) : Json(nullptr)},
            {"seconds", o.seconds}};
}

// How a run's std were found (FitResult::least_squares).
const char* std_from(const FitResult& f) { return f.least_squares() ? "least-squares" : "linearisation"; }

// The laser tracker's noise model, one line ("" for the isotropic default).
std::string format_instrument(const Identification& id)
{
    if (id.instrument != Instrument::LaserTracker) {
        return "";
    }
    const TrackerNoise& t = id.tracker;
    char buf[320];
    std::snprintf(buf, sizeof(buf),
                  "instrument: laser tracker at [%.1f, %.1f, %.1f] mm, each point weighted by its own covariance: "
                  "%.4g mm + %.4g mm/m along the beam, %.4g mm + %.4g mm/m across it\n",
                  t.at.x() * 1e3, t.at.y() * 1e3, t.at.z() * 1e3, t.radial_a * 1e3, t.radial_b * 1e3,
                  t.angular_a * 1e3, t.angular_b * 1e3);
    return buf;
}

Json instrument_json(const Identification& id)
{
    if (id.instrument != Instrument::LaserTracker) {
        return {{"name", instrument_name(id.instrument)}, {"sigma_position_mm", id.problem.sigma.position * 1e3}};
    }
    const TrackerNoise& t = id.tracker;
    return {{"name", instrument_name(id.instrument)},
            {"at_mm", {t.at.x() * 1e3, t.at.y() * 1e3, t.at.z() * 1e3}},
            {"sigma_radial", {t.radial_a * 1e3, t.radial_b * 1e3}},
            {"sigma_angular", {t.angular_a * 1e3, t.angular_b * 1e3}}};
}

// "predicted": the control poses' predicted position error (IdentifyRun::predicted).
Json predicted_json(const IdentifyRun& run)
{
    if (!run.predicted) {
        return nullptr;
    }
    return {{"position_mm", {{"mean", run.total.mean * 1e3}, {"p95", run.total.p95 * 1e3}}},
            {"parameters_mm", {{"mean", run.parameters.mean * 1e3}, {"p95", run.parameters.p95 * 1e3}}}};
}

// Per run, the predicted control error beside the measured one.
std::string format_predicted(const Identification& id)
{
    std::string s;
    for (const IdentifyRun& run : id.runs) {
        if (!run.predicted) {
            continue;
        }
        char buf[400];
        std::snprintf(buf, sizeof(buf),
                      "%s: predicted position error at the %zu control poses %.4f mm mean (p95 %.4f mm; the "
                      "parameters' uncertainty alone %.4f mm), measured %.4f mm\n",
                      solver_name(run.fit.solver), id.split.control.size(), run.total.mean * 1e3, run.total.p95 * 1e3,
                      run.parameters.mean * 1e3, run.after.control.position_mm.mean);
        s += buf;
    }
    return s;
}

std::string format_outliers(const Identification& id)
{
    const OutlierReport& o = id.outliers;
    if (o.mode == OutlierMode::Off) {
        return "";
    }
    std::string s = "\noutliers (--outliers " + std::string(o.mode == OutlierMode::List ? "LIST" : "auto") + "): ";
    const size_t all = id.split.calibration.size() + o.removed.size();
    if (o.mode == OutlierMode::Auto && !o.tested) {
        return s + "not tested: " + o.skipped + "\n";
    }
    if (o.mode == OutlierMode::Auto) {
        char buf[400];
        std::snprintf(buf, sizeof(buf),
                      "robust fit by IRLS (Huber, then Cauchy; %d rounds), robust scale %.3g; a pose whose "
                      "standardised residual with its leverage exceeds chi2_%d(%.6g) = %.3g is a gross error, at "
                      "most %.3g%% are removed\n",
                      o.detection.rounds, o.detection.scale, id.model.G, 1.0 - o.alpha, o.detection.threshold,
                      o.max_share * 100.0);
        s += buf;
    } else {
        s += "the poses named\n";
    }
    if (o.removed.empty()) {
        return s + "  none of the " + std::to_string(all) + " calibration poses removed\n";
    }
    s += "  removed " + std::to_string(o.removed.size()) + " of " + std::to_string(all) +
         " calibration poses; fitted without them:\n";
    char line[200];
    std::snprintf(line, sizeof(line), "  %12s %7s %12s %13s %9s\n", "id", "line", "residual mm", "standardised",
                  "leverage");
    s += line;
    for (const RemovedPose& r : o.removed) {
        std::snprintf(line, sizeof(line), "  %12s %7d %12.3f %13.4g %9.3g\n", r.id.c_str(), r.line,
                      id.runs[0].after_errors.position[r.pose] * 1e3, r.standardised, r.leverage);
        s += line;
    }
    return s + "  (residual: the pose's position error under the calibration fitted without it)\n";
}

}  // namespace

std::function<bool(const Progress&)> progress_on_stderr(const bool verbose)
{
    auto last_line = std::make_shared<double>(-1.0);
    return [verbose, last_line](const Progress& p) {
        if (p.seconds < *last_line) {
            *last_line = -1.0;  // a new run
        }
        const bool per_iteration = p.solver == Solver::Ipopt || p.solver == Solver::Linear;
        if (p.seconds > 1.0 && !(verbose && p.solver == Solver::Ipopt) &&
            (per_iteration || p.seconds >= *last_line + 1.0)) {
            std::fprintf(stderr, "%s\n", format_progress(p).c_str());
            *last_line = p.seconds;
        }
        return true;
    };
}

const double* Truth::find(const std::string& name) const
{
    for (size_t i = 0; i < names.size(); ++i) {
        if (names[i] == name) {
            return &values[i];
        }
    }
    return nullptr;
}

std::vector<std::string> fit_warnings(const Identification& id)
{
    std::vector<std::string> w;
    for (size_t r = 0; r < id.runs.size(); ++r) {
        const std::string prefix = id.runs.size() > 1 ? std::string(solver_name(id.runs[r].fit.solver)) + ": " : "";
        for (const std::string& s : id.runs[r].fit.warnings) {
            w.push_back(prefix + s);
        }
        if (r > 0) {
            const std::string why = meaningless(id, r);
            if (!why.empty()) {
                w.push_back(prefix + why);
            }
        }
    }
    if (id.problem.model != nullptr && id.model.G < 6 && !id.model.deficient.empty()) {
        std::string s = "this geometry cannot identify";
        for (const std::string& d : id.model.deficient) {
            s += " " + d;
        }
        w.push_back(s + " (not in the model; see rcal model)");
    }
    return w;
}

namespace {

// The forward selection's curve of run r as a table.
std::string format_selection(const Identification& id, const size_t r)
{
    const IdentifyRun& run = id.runs[r];
    const bool cv = id.select.mode == SelectMode::CrossValidated;
    std::ostringstream out;
    out << "forward selection (" << solver_name(run.fit.solver) << ", Sec. 11.3): criterion the mean position error";
    if (cv) {
        out << " held out, " << id.select.folds << "-fold cross-validation (seed " << id.select.seed
            << "); stop when it does not fall\n";
    } else {
        out << " over the calibration poses; stop when the best next parameter gains under "
            << fmt("%.3g", 100.0 * id.select.min_gain) << "%\n";
    }
    out << "  params  added          calibration mm" << (cv ? "   held-out mm" : "") << "    change\n";
    for (const SelectionStep& s : run.steps) {
        const std::string name = s.added < 0 ? "(start)" : id.model.params[static_cast<size_t>(s.added)].name;
        out << "  " << std::setw(6) << s.parameters << "  " << std::left << std::setw(14) << name << std::right
            << fmt(" %14.4f", s.calibration * 1e3);
        if (cv) {
            out << fmt(" %13.4f", s.held_out * 1e3);
        }
        out << (s.added < 0 ? std::string(10, ' ') : fmt("  %+7.1f%%", -100.0 * s.gain))
            << (s.added < 0 ? "" : s.accepted ? "  added" : "  not added") << "\n";
    }
    out << "  " << run.added.size() << " added; " << run.stop << "\n";
    return out.str();
}

}  // namespace

Json selection_json(const Identification& id, const size_t r)
{
    if (id.select.mode == SelectMode::Off) {
        return nullptr;
    }
    const IdentifyRun& run = id.runs[r];
    const bool cv = id.select.mode == SelectMode::CrossValidated;
    Json curve = Json::array();
    for (const SelectionStep& s : run.steps) {
        curve.push_back({{"parameters", s.parameters},
                         {"added", s.added < 0 ? Json(nullptr) : Json(id.model.params[static_cast<size_t>(s.added)].name)},
                         {"calibration_mm", number(s.calibration * 1e3)},
                         {"held_out_mm", cv ? number(s.held_out * 1e3) : Json(nullptr)},
                         {"gain", number(s.gain)},
                         {"accepted", s.accepted}});
    }
    return {{"mode", select_mode_name(id.select.mode)},
            {"criterion", "mean_position_error"},
            {"min_gain", cv ? Json(nullptr) : Json(id.select.min_gain)},
            {"folds", cv ? Json(id.select.folds) : Json(nullptr)},
            {"seed", cv ? Json(id.select.seed) : Json(nullptr)},
            {"added", names_of(id, run.added)},
            {"stop", run.stop},
            {"curve", curve}};
}

std::string format_fit(const Identification& id, const Robot& robot, const Dataset& data,
                       const std::vector<std::string>& warnings, const Truth* truth)
{
    const bool select = id.select.mode != SelectMode::Off;
    std::ostringstream out;
    const IdentifyRun& primary = id.runs[0];
    const FitResult& f = primary.fit;
    out << "rcal fit: " << robot.name << " (" << robot.joint_string() << ", G = " << id.model.G << "), "
        << approach_name(id.model.approach) << " model: " << id.initial.size() << " of " << id.model.params.size()
        << " parameters" << (select ? " + forward selection" : "") << "; mode " << mode_name(id.mode)
        << (id.eiv ? std::string(", errors in variables (") + (f.reduced ? "reduced" : "full space") + ")" : "")
        << "\n" << format_instrument(id);
    out << "poses: " << id.split.calibration.size() << " calibration"
        << (id.outliers.removed.empty() ? ""
                                        : " (" + std::to_string(id.outliers.removed.size()) + " more removed as outliers)")
        << ", " << id.split.control.size() << " control, of " << data.poses.size() << " in " << data.file << "\n";
    if (id.registration.registered) {
        const Eigen::Vector3d p = id.robot.world_T_base.translation() / robot.units.length_to_si;
        const Eigen::Vector3d rpy = matrix_to_rpy(id.robot.world_T_base.linear()) / robot.units.angle_to_si;
        char buf[320];
        std::snprintf(buf, sizeof(buf),
                      "registered the measurement frame first (%s), Horn/Kabsch on %zu tool points: base xyz [%.3f, "
                      "%.3f, %.3f] %s, rpy [%.4f, %.4f, %.4f] %s, rms %.3f mm\n",
                      id.registration.reason.c_str(), id.split.calibration.size(), p.x(), p.y(), p.z(),
                      robot.units.length.c_str(), rpy.x(), rpy.y(), rpy.z(), robot.units.angle.c_str(),
                      id.registration.registration.rms * 1e3);
        out << buf;
    }
    std::vector<TableRow> rows;
    TableRow before;
    before.label = "nominal";
    before.calibration = id.before.calibration;
    before.control = id.before.control;
    before.complete = id.before.complete;
    rows.push_back(before);
    for (size_t r = 0; r < id.runs.size(); ++r) {
        TableRow row;
        row.label = run_label(id, r, select) + (meaningless(id, r).empty() ? "" : " (!)");
        row.seconds = id.runs[r].seconds;
        row.calibration = id.runs[r].after.calibration;
        row.control = id.runs[r].after.control;
        row.complete = id.runs[r].after.complete;
        rows.push_back(row);
    }
    out << "\n" << format_tables(rows);
    for (size_t r = 0; r < id.runs.size(); ++r) {
        const FitResult& fr = id.runs[r].fit;
        out << solver_name(fr.solver) << ": " << fr.report.message << "; " << fr.report.iterations << " iterations, "
            << fr.report.evaluations << " evaluations" << (id.runs[r].fits > 1 ? ", " + std::to_string(id.runs[r].fits) + " fits" : "")
            << "\n";
    }
    out << format_predicted(id);
    out << format_outliers(id);
    const Resolution& res = f.resolution;
    out << "\nparameters (" << solver_name(f.solver) << "): std from "
        << (f.least_squares() ? std::string("the covariance at the least-squares solution")
                              : "a Gauss-Newton linearisation at " + std::string(solver_name(f.solver)) +
                                    "'s answer (not a least-squares solution: indicative only)")
        << ", scaled by the reduced chi-square " << fmt("%.3g", res.chi2_reduced) << " (chi2 " << fmt("%.4g", res.chi2) << " / "
        << res.dof << " dof); condition number " << fmt("%.3g", res.condition) << "\n";
    char head[160];
    std::snprintf(head, sizeof(head), "  %3s  %-10s %-12s %14s %12s  %-4s%s\n", "#", "parameter", "kind", "value", "std",
                  "unit", truth != nullptr ? "        truth   (est-truth)/std" : "");
    out << head;
    for (size_t j = 0; j < primary.selected.size(); ++j) {
        const Parameter& p = id.model.params[static_cast<size_t>(primary.selected[j])];
        const double fv = to_file(robot, p.kind);
        const double v = f.delta[primary.selected[j]] * fv;
        const double sd = res.std[static_cast<Eigen::Index>(j)] * fv;
        const bool added = std::find(primary.added.begin(), primary.added.end(), primary.selected[j]) != primary.added.end();
        char line[200];
        std::snprintf(line, sizeof(line), "  %3zu  %-10s %-12s %14.6f %12.6f  %-4s", j + 1, p.name.c_str(),
                      kind_name(p.kind), v, sd, unit_of(robot, p.kind).c_str());
        out << line;
        if (truth != nullptr) {
            const double* t = truth->find(p.name);
            const double tv = t != nullptr ? *t : 0.0;
            std::snprintf(line, sizeof(line), " %12.6f %10.2f", tv, (v - tv) / sd);
            out << line;
        }
        out << (added ? "  (added)" : "") << (f.at_its_bound(static_cast<int>(j)) ? "  (at its bound: std unreliable)" : "")
            << "\n";
    }
    if (res.chi2_reduced > 4.0) {
        out << "the residuals are " << fmt("%.3g", std::sqrt(res.chi2_reduced))
            << " times the stated noise: errors the model does not describe (compliance, temperature, the "
               "measurement) or too small sigmas; the std above include that factor\n";
    }
    if (id.eiv) {
        out << "joint corrections (errors in variables): rms " << fmt("%.4f", rms_joint_correction_deg(id, 0))
            << " deg over the revolute joints, sigma " << fmt("%.4f", id.problem.sigma.joint / kRadPerDeg) << " deg\n";
    }
    if (select) {
        for (size_t r = 0; r < id.runs.size(); ++r) {
            out << "\n" << format_selection(id, r);
        }
    }
    if (!warnings.empty()) {
        out << "\nwarnings:\n";
        for (const std::string& w : warnings) {
            out << "  " << w << "\n";
        }
    }
    return out.str();
}

Json report_json(const Identification& id, const Dataset& data, const Robot& robot, const Truth* truth,
                 const std::vector<std::string>& warnings)
{
    Json runs = Json::array();
    for (const IdentifyRun& run : id.runs) {
        runs.push_back({{"solver", solver_name(run.fit.solver)},
                        {"seconds", run.seconds},
                        {"iterations", run.fit.report.iterations},
                        {"before", sets_json(id.before, true)},
                        {"after", sets_json(run.after, true)},
                        {"predicted", predicted_json(run)}});
    }
    std::vector<char> control(data.poses.size(), 0);
    for (const size_t k : id.split.control) {
        control[k] = 1;
    }
    for (const RemovedPose& r : id.outliers.removed) {
        control[r.pose] = 2;
    }
    Json poses = Json::array();
    for (size_t k = 0; k < data.poses.size(); ++k) {
        const Pose& p = data.poses[k];
        poses.push_back({{"id", p.id.empty() ? std::to_string(k + 1) : p.id},
                         {"set", control[k] == 2 ? "out" : control[k] ? "ctl" : "cal"},
                         {"xyz_mm", {p.position.x() * 1e3, p.position.y() * 1e3, p.position.z() * 1e3}},
                         {"before_mm", id.before_errors.position[k] * 1e3},
                         {"after_mm", id.runs[0].after_errors.position[k] * 1e3}});
    }
    return {{"robot", robot.name},
            {"approach", approach_name(id.model.approach)},
            {"mode", mode_name(id.mode)},
            {"G", id.model.G},
            {"primary", 0},
            {"runs", runs},
            {"poses", poses},
            {"parameters", parameters_json(id, robot, 0, truth)},
            {"outliers", outliers_json(id)},
            {"outlier_test", outlier_test_json(id)},
            {"selection", selection_json(id, 0)},
            {"warnings", warnings}};
}


Json fit_json(const Identification& id, const Robot& robot, const std::vector<std::string>& warnings, const Truth* truth,
              const OutputTimes& times)
{
        const IdentifyRun& primary = id.runs[0];
    const FitResult& f = primary.fit;
    Json runs = Json::array();
    for (size_t r = 1; r < id.runs.size(); ++r) {
        const IdentifyRun& run = id.runs[r];
        runs.push_back({{"solver", solver_name(run.fit.solver)},
                        {"seconds", run.seconds},
                        {"iterations", run.fit.report.iterations},
                        {"termination", termination_name(run.fit.report.termination)},
                        {"message", run.fit.report.message},
                        {"meaningful", meaningless(id, r).empty()},
                        {"parameters", parameters_json(id, robot, r, truth)},
                        {"after", sets_json(run.after)},
                        {"predicted", predicted_json(run)},
                        {"std_from", std_from(run.fit)},
                        {"at_bound", selected_names(id, r, run.fit.at_bound)},
                        {"selected", names_of(id, run.added)},
                        {"selection", selection_json(id, r)}});
    }
    Json j = {
        {"solver", solver_name(f.solver)},
        {"approach", approach_name(id.model.approach)},
        {"mode", mode_name(id.mode)},
        {"seconds", primary.seconds},
        {"iterations", f.report.iterations},
        {"parameters", parameters_json(id, robot, 0, truth)},
        {"before", sets_json(id.before)},
        {"after", sets_json(primary.after)},
        {"predicted", predicted_json(primary)},
        {"selected", names_of(id, primary.added)},
        {"selection", selection_json(id, 0)},
        {"robot", robot.name},
        {"G", id.model.G},
        {"eiv", id.eiv},
        {"eiv_form", id.eiv ? (f.reduced ? "reduced" : "full") : "none"},
        {"instrument", instrument_json(id)},
        {"termination", termination_name(f.report.termination)},
        {"message", f.report.message},
        {"evaluations", f.report.evaluations},
        {"fits", primary.fits},
        {"chi2", number(f.resolution.chi2)},
        {"dof", f.resolution.dof},
        {"chi2_reduced", number(f.resolution.chi2_reduced)},
        {"condition", number(f.resolution.condition)},
        {"poorly_resolved", selected_names(id, 0, f.resolution.poor)},
        {"std_from", std_from(f)},
        {"at_bound", selected_names(id, 0, f.at_bound)},
        {"registration",
         {{"registered", id.registration.registered},
          {"reason", id.registration.reason},
          {"rms_mm", id.registration.registered ? Json(id.registration.registration.rms * 1e3) : Json(nullptr)}}},
        {"poses", {{"calibration", id.split.calibration.size()}, {"control", id.split.control.size()}}},
        {"warnings", warnings},
        {"outliers", outliers_json(id)},
        {"outlier_test", outlier_test_json(id)},
        {"stages", stages_json(id.stages, times.load, times.output)},
        {"runs", runs}};
    return j;
}

Json failure_json(const IdentifyOptions& options, const Robot& robot)
{
    return {{"solver", solver_name(options.solvers.empty() ? Solver::Ipopt : options.solvers[0])},
            {"approach", approach_name(options.approach)},
            {"mode", mode_name(options.mode)},
            {"robot", robot.name}};
}

Json failure_json(const IdentifyOptions& options, const Robot& robot, const Identification& id)
{
    Json j = failure_json(options, robot);
    const FitResult& f = id.runs[0].fit;
    j["seconds"] = id.runs[0].seconds;
    j["iterations"] = f.report.iterations;
    j["evaluations"] = f.report.evaluations;
    j["termination"] = termination_name(f.report.termination);
    j["message"] = f.report.message;
    j["G"] = id.model.G;
    j["eiv"] = id.eiv;
    j["dof"] = f.resolution.dof;
    j["condition"] = number(f.resolution.condition);
    j["poses"] = {{"calibration", id.split.calibration.size()}, {"control", id.split.control.size()}};
    j["before"] = sets_json(id.before);
    j["outliers"] = outliers_json(id);
    j["outlier_test"] = outlier_test_json(id);
    return j;
}

Identification identify_or_explain(const Robot& robot, const Dataset& data, const IdentifyOptions& options)
{
    Identification id = [&]() {
        try {
            return identify(robot, data, options);
        } catch (const ComputeError& e) {
            nlohmann::ordered_json failure = failure_json(options, robot);
            if (!e.context().empty()) {
                failure.update(nlohmann::ordered_json::parse(e.context()));
            }
            throw ComputeError(e.what(), failure.dump());
        }
    }();
    const std::string why = meaningless(id, 0);
    if (!why.empty()) {
        throw ComputeError(why, failure_json(options, robot, id).dump());
    }
    return id;
}

std::string format_stage_times(const StageTimes& s, const OutputTimes& times, const double total_seconds)
{
    char buf[400];
    std::snprintf(buf, sizeof(buf),
                  "rcal fit: stages [ms]: load %.2f, registration %.2f, model %.2f, outliers %.2f, assembly %.2f, "
                  "solve %.2f, analysis %.2f, statistics %.2f, output %.2f; total %.2f\n",
                  times.load * 1e3, s.registration * 1e3, s.model * 1e3, s.outliers * 1e3, s.assembly * 1e3,
                  s.solve * 1e3, s.analysis * 1e3, s.statistics * 1e3, times.output * 1e3, total_seconds * 1e3);
    return buf;
}

void write_fit_report(const std::string& dir, const nlohmann::ordered_json& report)
{
    make_report_directory(dir);
    write_file_atomic(dir + "/report.json", report.dump(1) + "\n");
    render_report(dir);
}

}  // namespace rcal
