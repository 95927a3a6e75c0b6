// Planning a measurement campaign before any data exists (`rcal plan`): choose K joint
// configurations that carry the most information about the identifiable parameters,
// and predict what a fit of them will reach.
//
// Information. A pose adds its G weighted identification rows J_k (the fit's own
// residual rows of calibration_problem.hpp at the nominal chain: the task rows of
// identifiability.hpp, divided by the sigmas; with errors in variables the reduced
// rows L^-1 J_x whose J^T J is the Schur complement of the joint corrections) to the
// information matrix M = M_0 + sum_k J_k^T J_k of the selected parameters in the fit's
// scaled variables (1 mm, 1 mrad). M^-1 is the parameter covariance of the
// linearised least-squares fit (the Gauss-Newton covariance the fit reports, Sec. 3.4).
// M_0 holds the poses already measured (--existing).
//
// Criteria (larger is better for D, smaller for I):
//   D  log det M: the volume of the confidence ellipsoid (D-optimality);
//   I  trace(M^-1 A), A = the mean over the working volume of P_v^T P_v, P_v the
//      3 x p tool-point rows at validation configuration v [m per scaled unit]: the
//      mean predicted position variance after calibration (I-optimality).
//
// Selection. Greedy D-optimal from a tiny ridge (every step adds the candidate with
// the largest log det(I_G + W^T W), W = L^-1 J_c^T with L L^T = M, a G x G Cholesky
// each; lazily, as log det is submodular: the first scan solves all candidates' rows
// at once, later steps re-evaluate only the best bounds), the factor L kept by
// rank-one updates (G per added pose); then exchanges on the chosen criterion:
// first Mitchell's DETMAX with excursions of one pose (add the best candidate, remove
// the pose whose removal costs least, until the pose removed is the one added), then
// Fedorov's exchange (the best swap of a chosen pose for one of the 64 best
// additions, by a 2G x 2G determinant or Woodbury trace each, until no swap gains).
// No exchange lowers the criterion. Everything is deterministic per seed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "data/dataset.hpp"
#include "fit/calibration_problem.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"

namespace rcal {

enum class Criterion : unsigned char { D, I };
/// "D" or "I" (either case); UsageError otherwise.
Criterion parse_criterion(const std::string& text);
const char* criterion_name(Criterion c);  ///< "D" | "I"

/// An axis-aligned box in the measurement frame [m].
struct Box {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();
    Eigen::Vector3d hi = Eigen::Vector3d::Zero();
    bool contains(const Eigen::Vector3d& p) const
    {
        return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    }
};

/// What a pose tells about which parameters, with which weights: the fit's model.
struct PlanModel {
    ErrorModel model;           ///< ModelDetail::Parameters of the robot
    std::vector<int> selected;  ///< estimated parameters (model indices, increasing)
    Sigmas sigma;
    bool eiv = false;

    int parameters() const { return static_cast<int>(selected.size()); }
    int G() const { return model.G; }
};

/// The weighted rows of each configuration [SI joints], stacked transposed: p x (G *
/// count), configuration k's rows in columns [G k, G k + G). Throws ComputeError where
/// the forward kinematics fails.
Eigen::MatrixXd information_rows(const PlanModel& m, const std::vector<Eigen::VectorXd>& configurations);

/// The tool point's rows (3 x p per configuration [m per scaled unit], stacked: row
/// 3 k + i is coordinate i of configuration k): the position error a parameter error
/// x makes there is P x.
Eigen::MatrixXd position_rows(const PlanModel& m, const std::vector<Eigen::VectorXd>& configurations);

/// Nominal tool points in the measurement frame [m] of configurations [SI].
std::vector<Eigen::Vector3d> tool_points(const Robot& robot, const std::vector<Eigen::VectorXd>& configurations);

/// How the selection runs.
struct SelectOptions {
    int poses = 0;                            ///< K
    Criterion criterion = Criterion::D;
    /// Exchange steps at most (each one scan of the candidates); 0: none.
    int max_exchanges = 0;
    /// Smallest distance between two chosen configurations (the largest joint
    /// difference, in the units of dist's configurations); 0: no constraint.
    double min_distance = 0.0;
};

/// The selection's outcome.
struct Selection {
    std::vector<size_t> chosen;  ///< candidate indices, in the order chosen
    int exchanges = 0;           ///< exchange steps that changed the design
    bool converged = true;       ///< the exchanges stopped on their own (not at max_exchanges)
};

/// Selects options.poses of the candidates (rows: information_rows of them, G rows
/// each) on top of the prior information M0 (p x p; existing poses, may be zero) as
/// the file comment says; A is the criterion I's matrix (p x p). joints (when
/// options.min_distance > 0) holds each candidate's configuration. Throws
/// ComputeError when fewer candidates than poses are allowed.
Selection select_poses(const Eigen::MatrixXd& rows, int G, const Eigen::MatrixXd& M0, const Eigen::MatrixXd& A,
                       const SelectOptions& options, const std::vector<Eigen::VectorXd>& joints = {});

/// Figures of a design's information matrix M (p x p, scaled variables).
struct DesignFigures {
    double log_det = 0.0;    ///< log det M (-inf when singular)
    /// Condition number of the weighted Jacobian with unit columns (sqrt of that of
    /// the correlation form of M); +inf when singular.
    double condition = 0.0;
    /// Borm & Menq's observability index O1: the geometric mean of those unit-column
    /// singular values over sqrt(poses).
    double o1 = 0.0;
    double i_value = 0.0;    ///< trace(M^-1 A) [m^2]: mean predicted position variance
    bool singular = false;   ///< M is not positive definite: the poses cannot identify the parameters
    Eigen::VectorXd param_std;  ///< per selected parameter [SI]: sqrt(diag M^-1) times its unit
    Eigen::MatrixXd covariance; ///< M^-1 [scaled units^2]
};

/// The figures of M with A (I's matrix) over poses poses; pm gives the units.
DesignFigures design_figures(const PlanModel& pm, const Eigen::MatrixXd& M, const Eigen::MatrixXd& A, int poses);

/// The information M0 + sum over the columns blocks listed of rows.
Eigen::MatrixXd information_of(const Eigen::MatrixXd& rows, int G, const std::vector<size_t>& blocks,
                               const Eigen::MatrixXd& M0);

/// An order of the points (rows of joint vectors, here normalised by the joint ranges)
/// for a short open tour: nearest neighbour from the first, then 2-opt until no
/// reversal shortens it (Euclidean distance). Returns a permutation of 0..n-1.
std::vector<size_t> short_tour(const std::vector<Eigen::VectorXd>& points);

}  // namespace rcal
