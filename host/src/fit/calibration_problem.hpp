// The identification problem of Sec. 3 as plain data (CalibrationProblem) and its
// weighted residuals with analytic Jacobians, in the two least-squares forms the
// estimators minimise.
//
// Variables. The selected parameter errors, scaled to O(1): x_j = delta_j / unit_j
// with unit 1 mm for translations and 1 mrad for rotations (kUnitLength,
// kUnitAngle). With errors in variables (EIV) also, per pose, the joint corrections
// z = dq / sigma_joint (one per joint), so the true joint values are q + dq and the
// prior of each z is N(0, 1).
//
// Residuals of pose k, G rows (task rows as in identifiability.hpp), each divided by
// its noise sigma:
//   rows 0-2  (p_measured - p_predicted) / sigma_position, or W_k (p_measured -
//             p_predicted) where the pose carries its own whitening W_k = S_k^(-1/2) of
//             its point's 3x3 covariance S_k (a laser tracker, instrument.hpp);
//   G = 5     the rotation vector e taking the predicted tool z axis onto the measured
//             one (rcal_axis_diff), its components along the predicted tool x and y
//             axes, / sigma_angle;
//   G = 6     w = log(R_measured R_predicted^T) (rcal_pose_diff), world frame,
//             / sigma_angle;
// predicted = the firmware FK (rcal_compute_fk, the code the robot runs) of the error
// model's chain compiled at delta, at q (+ dq with EIV). Pose measuring (Sec. 3.1) and
// pose matching (Sec. 3.2-3.3) share these residuals; they differ in where the noise
// is (the sigmas) and in whether the joints are corrected (EIV).
//
// Jacobians are exact: each column is the tool's world twist per unit of a parameter
// (the L-matrix columns of Eq. 26-31, identification_rows) or of a joint (the
// firmware's geometric Jacobian), mapped through the exact derivative of the
// residual's rotation term (the inverse right Jacobian of SO(3) for G = 6; the
// derivative of rcal_axis_diff for G = 5). Tests compare them with central
// differences; nothing here differentiates numerically.
//
// Two forms of the same objective
//   0.5 sum_k (|r_k(x, z_k)|^2 + |z_k|^2)   (the z terms only with EIV):
//   FullSpaceProblem     every z_k a local variable: the arrowhead of
//                        least_squares.hpp, as Ipopt sees it with errors in variables;
//   ReducedProblem       z_k eliminated inside each evaluation (variable projection):
//                        the inner minimum over z_k is solved per pose by Gauss-Newton,
//                        and the block becomes G rows r^ = L^T r, J^ = L^-1 J_x with
//                        L L^T = I + J_z J_z^T, whose J^T J is the Schur complement of
//                        the joint corrections and whose gradient and cost are exact
//                        at the inner minimum. The solver sees only the parameters.
// Without EIV both are the plain G rows per pose.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "data/dataset.hpp"
#include "fit/least_squares.hpp"
#include "model/error_model.hpp"
#include "model/identifiability.hpp"
#include "rcal/rcal_kinematics.h"
#include "util/format.hpp"

namespace rcal {

constexpr double kUnitLength = 1e-3;  ///< one scaled translation variable [m]
constexpr double kUnitAngle = 1e-3;   ///< one scaled rotation variable [rad]

/// Noise of the measurements, one sigma each [SI]. Defaults: a laser tracker or a
/// precise fixture (0.05 mm, 0.01 deg) and the encoder resolution of the chapter's
/// measuring robot (0.018 deg, Sec. 11.2).
struct Sigmas {
    double position = 0.05e-3;                         ///< tool point, per coordinate [m]
    double angle = 0.01 * kRadPerDeg;        ///< tool axis / orientation, per component [rad]
    double joint = 0.018 * kRadPerDeg;       ///< revolute joint reading [rad]
    double joint_length = 0.01e-3;                     ///< prismatic joint reading [m]
};

/// One calibration pose as the residuals read it.
struct PoseMeasurement {
    double q[RCAL_MAX_JOINTS] = {};     ///< recorded joint values [rad | m]
    rcal_transform_t measured{};        ///< measured tool pose in G (the rotation's x, y columns unused for G = 5)
    /// The position rows' whitening W (row-major, 1/m), replacing 1 / sigma_position
    /// when whitened: residual W (p_measured - p_predicted), Jacobian rows W times.
    bool whitened = false;
    double W[9] = {};
};

/// Gives pm the position whitening W (3x3, symmetric or not; W^T W = the inverse of its
/// point's covariance).
void set_position_whitening(PoseMeasurement& pm, const Eigen::Matrix3d& W);

/// What to identify from which poses: plain data, separate from any solver.
struct CalibrationProblem {
    /// The error model, non-owning; its chain includes the measurement frame
    /// (registered first where the fit registers it).
    const ErrorModel* model = nullptr;
    std::vector<PoseMeasurement> poses;  ///< the calibration poses
    std::vector<int> selected;           ///< estimated parameter indices into model->params, increasing
    /// Every parameter's error [SI], model->params.size() entries: the selected ones
    /// start from here, the others stay at these values (0: nominal).
    Eigen::VectorXd delta0;
    Sigmas sigma;
    bool eiv = false;                    ///< estimate each pose's joint corrections too
    double bound_length = 0.05;          ///< |translation error| <= this [m], every selected parameter
    double bound_angle = 5.0 * kRadPerDeg;  ///< |rotation error| <= this [rad]

    int G() const { return model->G; }
    int joints() const { return model->chain.joint_count(); }
    int parameters() const { return static_cast<int>(selected.size()); }
    /// Residual rows without the priors: G per pose.
    int rows() const { return G() * static_cast<int>(poses.size()); }
    /// Scale of selected variable j (kUnitLength or kUnitAngle).
    double unit(int j) const;
    /// Every parameter's error for scaled selected values x (parameters() entries).
    Eigen::VectorXd delta(const Eigen::VectorXd& x) const;
    /// The scaled selected values of delta.
    Eigen::VectorXd scaled(const Eigen::VectorXd& delta) const;
    /// Sigma of joint i's reading (joint or joint_length).
    double joint_sigma(int i) const;
    /// Checks the model, sizes, indices, sigmas and bounds; false with the reason.
    bool validate(std::string* why) const;
};

/// The poses listed (indices into data) as PoseMeasurement.
std::vector<PoseMeasurement> pose_measurements(const Dataset& data, const std::vector<size_t>& poses);

/// Evaluates the weighted residuals of single poses at a prepared parameter point.
/// prepare() is O(factors); evaluate() is reentrant between prepare calls.
class PoseResiduals {
public:
    /// problem must outlive this object and pass validate().
    explicit PoseResiduals(const CalibrationProblem& problem);

    const CalibrationProblem& problem() const { return problem_; }

    /// Compiles the chain for the scaled selected values x (parameters() entries).
    /// Cheap when x equals the last prepared point. Returns false if the chain is
    /// invalid there (e.g. non-finite x).
    bool prepare(const double* x);

    /// Residuals of pose k with scaled joint corrections z (joints() entries, or null
    /// for none): writes r[0, G); J_x (G x parameters(), row-major) if not null; J_z
    /// (G x joints(), row-major, per unit of z) if not null. Returns false if the FK
    /// fails (non-finite joints). No allocation.
    bool evaluate(size_t k, const double* z, double* r, double* J_x, double* J_z) const;

private:
    const CalibrationProblem& problem_;
    std::vector<double> x_;        ///< the prepared point
    bool prepared_ = false;
    ParamFrames frames_;           ///< G = 6 frames (full world twists) of every parameter
    std::vector<double> unit_;     ///< per selected parameter
    bool all_selected_ = false;    ///< selected == 0, 1, ..., every parameter in order
};

/// Which form a problem with EIV is solved in (see the file comment).
enum class EivForm : unsigned char {
    Auto,     ///< Full up to kReducedAbovePoses poses, Reduced above
    Full,     ///< the joint corrections are the solver's variables (the arrowhead)
    Reduced   ///< eliminated inside each evaluation
};

/// EivForm::Auto switches to the reduced form above this many poses. Measured on the
/// simulated 5-DOF dime data (bench_fit): both take a few ms up to about 250 poses,
/// beyond that MUMPS factoring the whole KKT system every iteration dominates the full
/// space (3.5 times the reduced form's time at 1000 poses, 4.7 at 100 000).
constexpr size_t kReducedAbovePoses = 250;

/// "auto", "full", "reduced"; UsageError for anything else.
EivForm parse_eiv_form(const std::string& text);
const char* eiv_form_name(EivForm f);

/// The objective with every z_k as a local variable (without EIV: no locals). Globals
/// bounded by the problem's bounds; locals unbounded with their N(0, 1) prior.
class FullSpaceProblem : public LeastSquaresProblem {
public:
    explicit FullSpaceProblem(const CalibrationProblem& problem);
    const LeastSquaresSpec& spec() const override { return spec_; }
    bool prepare(const double* x) const override;
    bool evaluate_block(size_t b, const double* x, double* residuals, double* jacobian) const override;

private:
    LeastSquaresSpec spec_;
    mutable PoseResiduals residuals_;
};

/// The objective with the z_k eliminated (variable projection, see the file comment).
/// Without EIV it is the plain problem. The inner Gauss-Newton starts from the last
/// solution of the same pose and stops one evaluation after a step below 1e-8 (at most
/// 20 evaluations); joint_corrections() gives the z of the last evaluation.
class ReducedProblem : public LeastSquaresProblem {
public:
    explicit ReducedProblem(const CalibrationProblem& problem);
    const LeastSquaresSpec& spec() const override { return spec_; }
    bool prepare(const double* x) const override;
    bool evaluate_block(size_t b, const double* x, double* residuals, double* jacobian) const override;
    /// z of pose k at the last evaluation (joints() entries; zero without EIV).
    const double* joint_corrections(size_t k) const;
    /// Starting values for the inner solves (poses() * joints() entries, pose-major).
    void set_joint_corrections(const Eigen::VectorXd& z) const;

private:
    LeastSquaresSpec spec_;
    mutable PoseResiduals residuals_;
    mutable std::vector<double> z_;  ///< per pose, joints() entries; each block writes only its own
};

/// The bounded start of both forms: globals from problem.delta0, scaled, with the
/// problem's bounds; locals 0.
void set_global_layout(const CalibrationProblem& problem, LeastSquaresSpec& spec);

/// Solves pose k's inner problem min_z |r(x, z)|^2 + |z|^2 by Gauss-Newton from z (in
/// place, joints() entries) at the prepared point, then writes the reduced block
/// (G rows) r^ and, if J_hat is not null, J^ (G x parameters(), row-major); see the file
/// comment. Without EIV (problem.eiv false) z is ignored and the block is the plain
/// one. Returns false if an evaluation fails.
bool reduced_pose(const PoseResiduals& residuals, size_t k, double* z, double* r_hat, double* J_hat);

}  // namespace rcal
