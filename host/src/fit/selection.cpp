#include "fit/selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "util/enum_names.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/random.hpp"

namespace rcal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const EnumName<SelectMode> kSelectModes[] = {{SelectMode::InSample, "in-sample"}, {SelectMode::CrossValidated, "cv"}};

// Fits run by one selection and their time.
struct Tally {
    SelectionResult& out;
    void count(const FitResult& f) const
    {
        ++out.fits;
        out.evaluation_seconds += f.evaluation_seconds;
        out.analysis_seconds += f.analysis_seconds;
    }
};

// The problem of the set `selected`, started from delta.
CalibrationProblem with_set(const CalibrationProblem& problem, const std::vector<int>& selected,
                            const Eigen::VectorXd& delta)
{
    CalibrationProblem p = problem;
    p.selected = selected;
    p.delta0 = delta;
    return p;
}

// Each calibration pose's held-out position error [m] under the set fitted k-fold
// (see the file comment of selection.hpp); empty when some fold's fit is not
// meaningful (the set cannot be resolved without that fold).
std::vector<double> held_out_errors(const CalibrationProblem& problem, const std::vector<int>& selected,
                                    const Eigen::VectorXd& start, const std::vector<int>& fold, const int folds,
                                    const FitOptions& fit_options, const Tally& tally)
{
    std::vector<double> e(problem.poses.size(), kNaN);
    for (int f = 0; f < folds; ++f) {
        CalibrationProblem train = with_set(problem, selected, start);
        train.poses.clear();
        std::vector<size_t> out;
        for (size_t k = 0; k < problem.poses.size(); ++k) {
            if (fold[k] == f) {
                out.push_back(k);
            } else {
                train.poses.push_back(problem.poses[k]);
            }
        }
        if (train.rows() <= train.parameters()) {
            return {};
        }
        const FitResult r = fit(train, fit_options);
        tally.count(r);
        if (!r.meaningful()) {
            return {};
        }
        for (const size_t k : out) {
            const std::vector<size_t> one = {k};
            e[k] = mean_position_error(problem, r.delta, &one);
        }
    }
    return e;
}

double mean_of(const std::vector<double>& v)
{
    return v.empty() ? kInf : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// The fall of the held-out error from `before` to `after` (per pose, the same poses)
// is real: its mean exceeds one standard error of the paired differences.
bool falls_significantly(const std::vector<double>& before, const std::vector<double>& after)
{
    if (before.empty() || after.empty() || before.size() < 2) {
        return false;
    }
    const size_t n = before.size();
    double sum = 0.0;
    double sq = 0.0;
    for (size_t k = 0; k < n; ++k) {
        const double d = before[k] - after[k];
        sum += d;
        sq += d * d;
    }
    const double mean = sum / static_cast<double>(n);
    const double var = std::max(0.0, (sq - static_cast<double>(n) * mean * mean) / static_cast<double>(n - 1));
    return mean > std::sqrt(var / static_cast<double>(n));
}

}  // namespace

SelectMode parse_select_mode(const std::string& text)
{
    if (const auto m = enum_value(kSelectModes, text)) {
        return *m;
    }
    throw UsageError("--select: unknown variant '" + text + "' (" + enum_choices(kSelectModes) +
                     "; the bare --select is in-sample)");
}

const char* select_mode_name(const SelectMode m) { return enum_name(kSelectModes, m, "off"); }

double mean_position_error(const CalibrationProblem& problem, const Eigen::VectorXd& delta,
                           const std::vector<size_t>* poses)
{
    const rcal_model_t chain = problem.model->chain.compile(delta);
    if (rcal_model_validate(&chain) != RCAL_OK) {
        throw ComputeError("the fitted chain is invalid (" + std::string(rcal_status_str(rcal_model_validate(&chain))) +
                           ")");
    }
    rcal_data_t work;
    rcal_data_init(&work, &chain);
    const size_t count = poses ? poses->size() : problem.poses.size();
    double sum = 0.0;
    for (size_t i = 0; i < count; ++i) {
        const PoseMeasurement& pm = problem.poses[poses ? (*poses)[i] : i];
        rcal_real_t q[RCAL_MAX_JOINTS];
        for (int j = 0; j < problem.joints(); ++j) {
            q[j] = static_cast<rcal_real_t>(pm.q[j]);
        }
        if (rcal_compute_fk(&chain, &work, q) != RCAL_OK) {
            throw ComputeError("forward kinematics failed at a calibration pose");
        }
        const rcal_transform_t* T = rcal_get_tool_pose(&work);
        const double dx = pm.measured.p[0] - T->p[0];
        const double dy = pm.measured.p[1] - T->p[1];
        const double dz = pm.measured.p[2] - T->p[2];
        sum += std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    return count ? sum / static_cast<double>(count) : kNaN;
}

std::vector<int> assign_folds(const size_t poses, const int folds, const std::uint64_t seed)
{
    if (folds < 2 || static_cast<size_t>(folds) > poses) {
        throw UsageError("--folds must be 2.." + std::to_string(poses) + " (the calibration poses), not " +
                         std::to_string(folds));
    }
    std::vector<size_t> order(poses);
    std::iota(order.begin(), order.end(), size_t{0});
    Rng rng(seed);
    for (size_t i = 0; i + 1 < poses; ++i) {
        std::swap(order[i], order[i + static_cast<size_t>(rng.below(poses - i))]);
    }
    std::vector<int> fold(poses);
    for (size_t i = 0; i < poses; ++i) {
        fold[order[i]] = static_cast<int>(i % static_cast<size_t>(folds));
    }
    return fold;
}

SelectionResult forward_select(const CalibrationProblem& problem, const std::vector<int>& candidates,
                               const FitOptions& fit_options, const SelectionOptions& options)
{
    if (options.mode == SelectMode::Off) {
        throw ComputeError("forward_select: no selection asked for");
    }
    const bool cv = options.mode == SelectMode::CrossValidated;
    SelectionResult out;
    const Tally tally{out};
    const std::vector<int> fold = cv ? assign_folds(problem.poses.size(), options.folds, options.seed) : std::vector<int>();

    out.fit = fit(problem, fit_options);
    tally.count(out.fit);
    if (!out.fit.meaningful()) {
        throw ComputeError("--select: the starting set cannot be fitted: " +
                           (out.fit.report.success() ? std::string("some of its parameters are unresolved")
                                                     : out.fit.report.message));
    }
    std::vector<int> current = problem.selected;
    SelectionStep start;
    start.parameters = static_cast<int>(current.size());
    start.calibration = mean_position_error(problem, out.fit.delta);
    std::vector<double> held = cv ? held_out_errors(problem, current, out.fit.delta, fold, options.folds, fit_options, tally)
                                  : std::vector<double>();
    start.held_out = cv ? mean_of(held) : kNaN;
    start.gain = kNaN;
    start.accepted = true;
    out.steps.push_back(start);

    std::vector<int> left;
    for (const int c : candidates) {
        if (std::find(current.begin(), current.end(), c) == current.end()) {
            left.push_back(c);
        }
    }
    out.stop = "no parameter left";
    while (!left.empty()) {
        const SelectionStep& last = out.steps.back();
        FitResult best;
        double best_error = kInf;
        size_t best_at = left.size();
        for (size_t i = 0; i < left.size(); ++i) {
            std::vector<int> trial = current;
            trial.push_back(left[i]);
            std::sort(trial.begin(), trial.end());
            FitResult f = fit(with_set(problem, trial, out.fit.delta), fit_options);  // from the current solution
            tally.count(f);
            if (!f.meaningful()) {
                continue;
            }
            const double e = mean_position_error(problem, f.delta);
            if (best_at == left.size() || e < best_error) {
                best = std::move(f);
                best_error = e;
                best_at = i;
            }
        }
        if (best_at == left.size()) {
            out.stop = "no remaining parameter can be resolved by the data";
            break;
        }
        std::vector<int> next = current;
        next.push_back(left[best_at]);
        std::sort(next.begin(), next.end());
        SelectionStep step;
        step.added = left[best_at];
        step.parameters = static_cast<int>(next.size());
        step.calibration = best_error;
        std::vector<double> next_held;
        if (cv) {
            next_held = held_out_errors(problem, next, best.delta, fold, options.folds, fit_options, tally);
            step.held_out = mean_of(next_held);
            step.gain = (last.held_out - step.held_out) / last.held_out;
            step.accepted = falls_significantly(held, next_held);
        } else {
            step.held_out = kNaN;
            step.gain = (last.calibration - step.calibration) / last.calibration;
            step.accepted = step.gain >= options.min_gain;
        }
        out.steps.push_back(step);
        if (!step.accepted) {
            out.stop = cv ? "the held-out error did not fall by more than its standard error"
                          : "gain under " + fmt("%.3g", 100.0 * options.min_gain) + "%";
            break;
        }
        current = next;
        held = std::move(next_held);
        out.added.push_back(left[best_at]);
        left.erase(left.begin() + static_cast<std::ptrdiff_t>(best_at));
        out.fit = std::move(best);
    }
    out.selected = current;
    return out;
}

}  // namespace rcal
