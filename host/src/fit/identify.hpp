// What `rcal fit` does between reading its files and printing: split the poses,
// register the measurement frame where needed, build the error model, choose the
// parameters, run one or more estimators (with the forward selection if asked), and
// measure every result on the calibration, control and complete sets. Before the
// solvers run, gross errors among the calibration poses are found and left out
// (outliers.hpp), unless told otherwise. The command and the benchmarks share it, so
// the figures they print come from the same code.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "data/dataset.hpp"
#include "data/registration.hpp"
#include "data/split.hpp"
#include "fit/calibration_problem.hpp"
#include "fit/fit.hpp"
#include "fit/instrument.hpp"
#include "fit/outliers.hpp"
#include "fit/prediction.hpp"
#include "fit/selection.hpp"
#include "fit/statistics.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "util/format.hpp"

namespace rcal {

/// Where the noise is (Sec. 3.1-3.3).
enum class Mode : unsigned char {
    Measuring,  ///< joints commanded exactly, pose measured with noise (Sec. 3.1)
    Matching    ///< poses known (e.g. the dime), joints read with noise (Sec. 3.2-3.3)
};
/// "measuring", "matching"; UsageError otherwise.
Mode parse_mode(const std::string& text);
const char* mode_name(Mode m);

/// What to do about gross errors in the calibration poses (outliers.hpp).
enum class OutlierMode : unsigned char {
    Auto,  ///< test every calibration pose, remove the gross errors, refit without them
    Off,   ///< fit every calibration pose
    List   ///< remove the poses named (by id), no test
};

struct OutlierPolicy {
    OutlierMode mode = OutlierMode::Auto;
    std::vector<std::string> ids;  ///< OutlierMode::List: the pose ids to remove
    /// Auto refuses (ComputeError) to remove more than this share of the calibration
    /// poses: so many bad poses mean bad data or a wrong model, not a few bad rows.
    double max_share = 0.10;
    OutlierOptions test;
};

/// "auto", "off", or a comma list of pose ids; UsageError for an empty one.
OutlierPolicy parse_outlier_policy(const std::string& text);
const char* outlier_mode_name(OutlierMode m);

/// A calibration pose left out of the fit.
struct RemovedPose {
    size_t pose = 0;             ///< index into the data
    std::string id;              ///< its id (its 1-based row number without an id column)
    int line = 0;                ///< its line in the data file
    /// From the test (NaN for OutlierMode::List): standardised residual t_k, the
    /// chi2_G(1 - alpha) threshold it exceeds, leverage, robust weight.
    double standardised = 0.0;
    double leverage = 0.0;
    double weight = 0.0;
};

struct OutlierReport {
    OutlierMode mode = OutlierMode::Off;
    double alpha = 0.0;                ///< the policy's test.alpha
    double max_share = 0.0;            ///< the policy's max_share
    bool tested = false;               ///< the test ran (Auto, on a meaningful least-squares fit)
    std::string skipped;               ///< why Auto did not test ("" if it did)
    OutlierDetection detection;        ///< of the calibration poses before any removal
    std::vector<size_t> tested_poses;  ///< the data indices detection.poses refers to
    std::vector<RemovedPose> removed;  ///< largest t_k first (Auto), or as listed
    double seconds = 0.0;              ///< the test's own wall time (least-squares fit included)
};

struct IdentifyOptions {
    Approach approach = Approach::ModInc;
    std::vector<Solver> solvers = {Solver::Ipopt};  ///< the first is the primary
    Mode mode = Mode::Measuring;
    /// Errors in variables; default: on with Mode::Matching, and in either mode when the
    /// encoder noise is known (joint_noise_known()).
    std::optional<bool> eiv;
    /// sigma.joint / sigma.joint_length were stated (--sigma-joint, --sigma-joint-length),
    /// not the defaults. Where not stated, identify() and plan_model() take the robot's
    /// own (Robot::encoder_noise, with_encoder_noise).
    bool sigma_joint_stated = false;
    bool sigma_joint_length_stated = false;
    /// Names of the parameters to estimate; empty = every parameter of the model.
    std::vector<std::string> params;
    /// Forward selection from params (Sec. 11.3, selection.hpp); its folds are dealt by
    /// `seed` (select.seed is not read: one seed for the split and the folds).
    SelectionOptions select;
    std::optional<std::string> control;              ///< --control N|FRACTION
    std::uint64_t seed = 1;                          ///< of the split and of the selection's folds
    Sigmas sigma;
    /// The instrument's noise model (instrument.hpp): Isotropic uses sigma.position for
    /// every point; LaserTracker weighs each point by its own covariance from tracker.
    Instrument instrument = Instrument::Isotropic;
    TrackerNoise tracker;
    double bound_length = 0.05;                      ///< [m]
    double bound_angle = 5.0 * kRadPerDeg;  ///< [rad]
    double register_threshold = kRegisterAboveMeanError;
    FitOptions fit;                                  ///< solver is set per run
    OutlierPolicy outliers;

    /// The encoder noise is known: stated in the options or (after with_encoder_noise)
    /// by the robot; then it enters the weights by default.
    bool joint_noise_known() const { return sigma_joint_stated || sigma_joint_length_stated; }
    /// Whether the joint corrections are estimated: eiv, else on with Mode::Matching or
    /// a known encoder noise.
    bool errors_in_variables() const { return eiv.value_or(mode == Mode::Matching || joint_noise_known()); }
};

/// options with the robot's encoder noise (Robot::encoder_noise) in sigma.joint /
/// sigma.joint_length where the options do not state their own (a stated sigma wins);
/// what the robot gives counts as stated, so errors in variables come on by default.
IdentifyOptions with_encoder_noise(const Robot& robot, IdentifyOptions options);

/// The statistics of one chain on the three sets.
struct SetStatistics {
    Statistics calibration;
    Statistics control;
    Statistics complete;
};
SetStatistics set_statistics(const PoseErrors& errors, const Split& split);

/// One estimator's outcome.
struct IdentifyRun {
    FitResult fit;
    std::vector<int> selected;           ///< estimated parameters (model indices, increasing)
    std::vector<int> added;              ///< by the forward selection, in order
    std::vector<SelectionStep> steps;    ///< the forward selection's curve (selection.hpp)
    std::string stop;                    ///< why the selection ended ("" without one)
    int fits = 1;                        ///< fits run (more with the selection)
    double seconds = 0.0;                ///< wall time of the run (selection included)
    PoseErrors after_errors;             ///< the calibrated chain on every pose
    SetStatistics after;
    /// The position error the fit predicts at the control poses (prediction.hpp) from
    /// its parameter covariance: `parameters` that alone, `total` with the noise of a
    /// measurement added at the scale the residuals show (sigma_position, and with
    /// errors in variables the encoders' sigmas, each times sqrt(chi2_reduced)), the
    /// figure to set beside the measured after.control. Empty (predicted false)
    /// without control poses or when the fit is not meaningful.
    bool predicted = false;
    PositionPrediction parameters;
    PositionPrediction total;
};

/// Wall time per stage [s].
struct StageTimes {
    double registration = 0.0;
    double model = 0.0;
    double assembly = 0.0;  ///< residuals, Jacobians and J^T J (every run)
    double solve = 0.0;     ///< the solvers' own work (Ipopt/MUMPS, SPQR, Nelder-Mead, filter updates)
    double analysis = 0.0;  ///< covariance, rank and condition
    double statistics = 0.0;
    double outliers = 0.0;  ///< the outlier test (its least-squares fit, the robust fit, the test)
};

struct Identification {
    Robot robot;                     ///< as fitted: the measurement frame registered where it was
    BaseRegistration registration;
    ErrorModel model;                ///< ModelDetail::Parameters of robot
    Split split;                     ///< the calibration set without the removed outliers
    OutlierReport outliers;
    Mode mode = Mode::Measuring;
    bool eiv = false;
    Instrument instrument = Instrument::Isotropic;
    TrackerNoise tracker;            ///< with Instrument::LaserTracker
    std::vector<int> initial;        ///< the parameters asked for (model indices)
    SelectionOptions select;         ///< the forward selection asked for (seed: the split's)
    PoseErrors before_errors;        ///< the nominal chain on every pose (registered with base: auto)
    SetStatistics before;
    std::vector<IdentifyRun> runs;   ///< one per solver, the primary first
    StageTimes stages;
    /// The problem of the runs before any selection. Its model pointer is set by
    /// problem_of (an Identification may be moved); use that.
    CalibrationProblem problem;
    /// Joints that hardly move over the calibration poses ("joint 1 moves over 0 deg
    /// only"), "" if none: said when parameters are unresolved.
    std::string narrow_joints;

    /// The problem of run r (its selected parameters), pointing at this->model.
    CalibrationProblem problem_of(size_t r) const;
};

/// Runs the identification (see the file comment). Throws UsageError for an unknown
/// parameter name (listing the valid ones) or a split that does not fit the data;
/// ComputeError when the calibration poses have fewer residual rows than the
/// parameters, when a registration or the model fails, or when --select cannot start
/// (UsageError for folds that do not fit the calibration poses).
/// Outliers (options.outliers): Auto fits every calibration pose by least squares with
/// Ipopt, tests them (detect_outliers), removes the flagged ones and then runs the
/// solvers on the rest; ComputeError naming them when more than max_share are flagged.
/// List removes the poses named (UsageError for an id that is not a calibration pose).
/// A run that does not converge or cannot resolve its parameters is returned as it is:
/// see meaningless().
Identification identify(const Robot& robot, const Dataset& data, const IdentifyOptions& options);

/// Why run r of id is not a meaningful calibration ("" when it is): the solver's
/// failure, or the parameters the data cannot resolve, named, with what they mix with
/// and what to do.
std::string meaningless(const Identification& id, size_t r = 0);

/// The model indices of the names, in model order; UsageError naming an unknown one
/// and listing the model's names.
std::vector<int> parameter_indices(const ErrorModel& model, const std::vector<std::string>& names,
                                   const std::string& robot_name);

}  // namespace rcal
