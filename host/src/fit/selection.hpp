// The forward parameter selection of Sec. 11.3 ("an improved calibration program
// which is able to decide which parameters should be important"): start from a
// reduced set, fit it, then fit the set plus each remaining parameter in turn; the
// one whose fit gives the lowest residual error E* is added, and the search repeats
// from the new set. The criterion is the chapter's residual error: the MEAN POSITION
// ERROR over the calibration poses, |p_measured - p_predicted| at the recorded joints
// (the firmware's FK of the fitted chain; no joint corrections, whatever the fit
// estimated), not the weighted least-squares residual the estimators minimise.
//
//   in-sample  the chapter's rule: stop when the best next parameter improves the
//              mean position error by less than 5% (min_gain).
//   cv         the same path (the best next parameter by the in-sample criterion),
//              but its length chosen by k-fold cross-validation: the calibration poses
//              are dealt into `folds` folds (a shuffle by `seed`, the same on every
//              machine); each set is fitted k times, each time without one fold, and
//              the held-out error is the mean position error of every pose under the
//              fit that did not see it. The selection stops when adding the best next
//              parameter does not lower the held-out error by more than one standard
//              error of the change (the paired per-pose differences: sd / sqrt(K)),
//              so that a parameter is kept only for a fall the data can tell from the
//              fold-to-fold noise; the set kept is the one before.
//
// Every point of the path (the starting set, then each best addition tried,
// including the one that stopped the search) is returned as the curve: criterion
// against the number of parameters.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fit/calibration_problem.hpp"
#include "fit/fit.hpp"

namespace rcal {

enum class SelectMode : unsigned char {
    Off,             ///< fit the parameters given
    InSample,        ///< the chapter's 5% rule on the calibration poses' mean position error
    CrossValidated   ///< stop when the held-out mean position error stops falling
};

/// "in-sample", "cv"; UsageError otherwise.
SelectMode parse_select_mode(const std::string& text);
const char* select_mode_name(SelectMode m);

struct SelectionOptions {
    SelectMode mode = SelectMode::Off;
    /// InSample: stop when the relative fall of the mean position error is below this.
    double min_gain = 0.05;
    int folds = 5;           ///< CrossValidated: k of the k-fold split (2..calibration poses)
    std::uint64_t seed = 1;  ///< CrossValidated: of the folds' shuffle
};

/// One point of the selection's curve.
struct SelectionStep {
    int added = -1;            ///< model index of the parameter added here (-1: the starting set)
    int parameters = 0;        ///< the set's size
    double calibration = 0.0;  ///< mean position error over the calibration poses [m], the set fitted to all
    double held_out = 0.0;     ///< CrossValidated: mean held-out position error [m]; NaN otherwise
    /// Relative fall of the criterion (calibration, or held_out with cv) from the
    /// point before (NaN for the starting set).
    double gain = 0.0;
    bool accepted = false;     ///< the set is kept (the starting set always)
};

struct SelectionResult {
    FitResult fit;                    ///< the fit of the final set (every calibration pose)
    std::vector<int> selected;        ///< the final set (model parameter indices, increasing)
    std::vector<int> added;           ///< model parameter indices added, in order
    std::vector<SelectionStep> steps; ///< the curve: the starting set, then each best addition tried
    /// Why the search ended: "gain under 5%", "the held-out error did not fall by more
    /// than its standard error", "no
    /// parameter left", "no remaining parameter can be resolved by the data".
    std::string stop;
    int fits = 0;                     ///< fits run in all (cv: with the folds')
    double evaluation_seconds = 0.0;  ///< summed over every fit
    double analysis_seconds = 0.0;    ///< summed over every fit
};

/// The mean position error [m] over the poses listed (indices into problem.poses;
/// every pose when null) of the chain at delta: |p_measured - p| with p the firmware's
/// FK at the recorded joints. ComputeError if the chain is invalid or the FK fails.
double mean_position_error(const CalibrationProblem& problem, const Eigen::VectorXd& delta,
                           const std::vector<size_t>* poses = nullptr);

/// The fold (0..folds-1) of each of `poses` poses: a Fisher-Yates shuffle by seed,
/// dealt round robin, so fold sizes differ by at most one. UsageError unless 2 <=
/// folds <= poses.
std::vector<int> assign_folds(size_t poses, int folds, std::uint64_t seed);

/// The forward selection (see the file comment) from problem.selected over candidates
/// (model parameter indices; those already selected are skipped), each fit run with
/// fit_options; candidates whose fit is not meaningful are skipped. Throws
/// ComputeError if the starting set's fit is not meaningful (naming the reason), and
/// UsageError for bad folds. options.mode must not be Off.
SelectionResult forward_select(const CalibrationProblem& problem, const std::vector<int>& candidates,
                               const FitOptions& fit_options, const SelectionOptions& options);

}  // namespace rcal
