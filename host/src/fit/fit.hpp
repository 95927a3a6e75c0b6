// The estimators of Sec. 3.4 on a CalibrationProblem and the analysis of what the data
// can resolve (the forward selection of Sec. 11.3 is selection.hpp).
//
//   ipopt   Ipopt on the sparse least-squares problem (default): exact gradient,
//           Gauss-Newton Hessian, bounds; with errors in variables in the full space
//           (the arrowhead) or reduced (calibration_problem.hpp, EivForm).
//   linear  iterative linearisation (Eq. 10): each step the least-squares solution of
//           the linearised system by SuiteSparseQR (with EIV the sparse arrowhead
//           Jacobian and its prior rows), until E_it = |b| / k is stable.
//   amoeba  Nelder-Mead (NLopt) on E_op, the mean over poses of the weighted residual
//           norm |r_k| (the chapter's mean Euclidean error, the angle rows weighted
//           by sigma_position / sigma_angle); restarted from its best point until a
//           restart gains nothing. No errors in variables (the joint corrections are
//           not its variables).
//   kalman  the extended Kalman filter of Sec. 3.4 over the poses in their order:
//           state the scaled parameter errors, P0 = diag(bound^2), measurement noise
//           R = I in weighted units (plus J_z J_z^T, the joints' noise carried to the
//           pose, with EIV); Joseph-form covariance update. passes > 1 runs the poses
//           again from the last estimate with P reset to P0.
//
// After any of them the same analysis (analyze) at the solution: the joint corrections
// that fit best there (EIV), chi-square, the column-scaled Jacobian's condition
// number, which selected parameters the data cannot resolve (a rank-revealing QR in
// the parameters' order) and the standard deviations from the covariance, scaled by
// the reduced chi-square.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fit/calibration_problem.hpp"
#include "fit/solve_report.hpp"

namespace rcal {

enum class Solver : unsigned char { Ipopt, Linear, Amoeba, Kalman };

/// "ipopt", "linear", "amoeba", "kalman"; UsageError for anything else.
Solver parse_solver(const std::string& text);
const char* solver_name(Solver s);
/// A comma list of solvers or "all" (ipopt,linear,amoeba,kalman); the first is the
/// primary. UsageError for an unknown or repeated name.
std::vector<Solver> parse_solver_list(const std::string& text);

/// A parameter column within this normalised distance of the span of the others
/// (its standard deviation 100 times what it would be alone) is reported as poorly
/// resolved.
constexpr double kPoorlyResolved = 1e-2;

/// What one estimator run reports while it works.
struct Progress {
    Solver solver = Solver::Ipopt;
    int iteration = 0;       ///< iteration (amoeba: evaluations, kalman: poses done)
    double objective = 0.0;  ///< the solver's own objective (cost, E_it, E_op, residual)
    double seconds = 0.0;    ///< since the run started
};

/// "ipopt   iter   3  objective 1.234567e-05  0.012 s"
std::string format_progress(const Progress& p);

struct FitOptions {
    Solver solver = Solver::Ipopt;
    EivForm eiv_form = EivForm::Auto;
    int threads = 0;              ///< threads of the Jacobian assembly (0: every core)
    bool verbose = false;         ///< Ipopt's own log on stderr
    int max_iterations = 100;     ///< ipopt and linear
    int max_evaluations = 0;      ///< amoeba's cap over all restarts (0: default_evaluations)
    int kalman_passes = 1;
    /// Called after every iteration (amoeba: every 2000 evaluations; kalman: every
    /// 1000 poses); return false to stop the run.
    std::function<bool(const Progress&)> on_progress;
};

/// What the data can resolve at a solution.
struct Resolution {
    int rows = 0;                 ///< residual rows (G per pose)
    int dof = 0;                  ///< rows - resolved parameters (an unresolved one fits nothing)
    double chi2 = 0.0;            ///< 2 x cost at the solution (with the joint corrections' priors)
    double chi2_reduced = 0.0;    ///< chi2 / dof (NaN when dof <= 0)
    /// Condition number of the weighted Jacobian (with EIV: its Schur complement) with
    /// unit columns; +infinity when a column is zero.
    double condition = 0.0;
    /// Per selected parameter [SI]: sqrt(chi2_reduced * diag of the covariance);
    /// NaN for unresolved ones or when dof <= 0.
    Eigen::VectorXd std;
    /// The selected parameters' covariance [SI: m^2, rad^2, m rad], chi2_reduced (J^T J)^-1
    /// of the resolved ones (parameters() square; NaN in the rows and columns of
    /// unresolved ones, and everywhere when dof <= 0); std is the root of its diagonal.
    Eigen::MatrixXd covariance;
    /// Per selected parameter: distance of its unit column from the span of all the
    /// other resolved ones (1 alone, 0 dependent; 0 for unresolved ones).
    Eigen::VectorXd independence;
    /// Positions (into CalibrationProblem::selected) the data cannot resolve: a column
    /// within kRankTolerance of the span of the columns before it, or without effect.
    std::vector<int> unresolved;
    /// Per unresolved parameter: positions of the resolved ones its column is made of,
    /// largest share first (at most 4).
    std::vector<std::vector<int>> partners;
    std::vector<int> poor;        ///< resolved positions with independence < kPoorlyResolved
};

struct FitResult {
    Solver solver = Solver::Ipopt;
    SolveReport report;           ///< how the estimator ended (x: its own variables)
    bool eiv = false;
    bool reduced = false;         ///< ipopt ran on the reduced form
    Eigen::VectorXd x;            ///< scaled selected values at the solution
    Eigen::VectorXd delta;        ///< every parameter's error [SI]
    Eigen::VectorXd z;            ///< scaled joint corrections, pose-major (EIV), else empty
    Resolution resolution;
    /// sqrt(chi2 / rows): the weighted rms residual, in sigmas.
    double residual = 0.0;
    std::vector<std::string> warnings;
    /// Positions (into selected) of the parameters that end within kNearBound of their
    /// bound: the bound holds them, so their std (of the unconstrained linearisation)
    /// is unreliable; fit() warns naming each.
    std::vector<int> at_bound;
    double seconds = 0.0;             ///< the whole run, analysis included
    double evaluation_seconds = 0.0;  ///< of which residuals, Jacobians, J^T J (the assembly)
    double analysis_seconds = 0.0;    ///< of which the analysis

    /// The std are those of a least-squares solution (ipopt, linear). amoeba and kalman
    /// minimise something else: theirs come from the Gauss-Newton linearisation of the
    /// weighted residuals at their answer and are indicative only.
    bool least_squares() const { return solver == Solver::Ipopt || solver == Solver::Linear; }
    bool at_its_bound(int j) const;  ///< j (a position into selected) is in at_bound

    /// The estimator ended well and every selected parameter is resolved.
    bool meaningful() const { return report.success() && resolution.unresolved.empty(); }
};

/// Runs options.solver on problem (which must validate: ComputeError otherwise), then
/// analyze. Never throws for a failed solve: see report and warnings.
FitResult fit(const CalibrationProblem& problem, const FitOptions& options);

/// The analysis at scaled selected values x; z (scaled joint corrections, pose-major)
/// starts the inner solves, or is empty. Writes the best z there into *z_out if not
/// null. threads as FitOptions. Cost: one reduced linearisation (threaded) and an
/// eigendecomposition and a QR of parameters() x parameters(). Without errors in
/// variables a caller that has J^T J at x (the solver's own last linearisation:
/// SolveReport::normal_at_x) and the cost there passes them as normal and cost, and the
/// linearisation is skipped (the reduced problem is then the plain one: same residuals).
Resolution analyze(const CalibrationProblem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                   int threads, Eigen::VectorXd* z_out = nullptr, const Eigen::MatrixXd* normal = nullptr,
                   double cost = 0.0);

/// A parameter whose |value| is at or beyond this share of its bound is at its bound.
constexpr double kNearBound = 0.98;

/// amoeba's default evaluation cap for m parameters: 2000 m^2, at least 200 000 (and at
/// most 10^8): 1.25 million for 25.
int default_evaluations(int parameters);

}  // namespace rcal
