// What every rcal solver returns (Ceres's Solver::Summary idea): it starts as "not
// run / failure" and the solver fills it in, so a report nobody filled never reads
// as a success.
#pragma once

#include <string>

#include <Eigen/Core>

namespace rcal {

enum class Termination : unsigned char {
    NotRun,           ///< the solver was never started (the initial state)
    Converged,        ///< the solver's tolerances were met
    Acceptable,       ///< only the looser "acceptable" tolerances were met
    MaxIterations,    ///< stopped at the iteration or evaluation limit
    MaxTime,          ///< stopped at the time limit
    UserStop,         ///< a callback asked to stop
    EvaluationError,  ///< the problem could not be evaluated (non-finite values)
    Failure           ///< anything else: diverged, invalid problem, internal error
};

/// "converged", "max-iterations", ... (stable names, for reports and JSON).
const char* termination_name(Termination t);

struct SolveReport {
    Termination termination = Termination::NotRun;
    std::string message = "not run";  ///< the solver's own words on how it ended
    int iterations = 0;               ///< solver iterations (Nelder-Mead: evaluations)
    int evaluations = 0;              ///< cost evaluations
    double initial_cost = 0.0;        ///< objective at the start point
    double final_cost = 0.0;          ///< objective at x
    double seconds = 0.0;             ///< wall time of the whole solve
    double evaluation_seconds = 0.0;  ///< part of it spent evaluating the problem (residuals, Jacobian, normal equations)
    Eigen::VectorXd x;                ///< the last iterate (empty if never run)
    /// The Gauss-Newton matrix J^T J (+ prior; dense, symmetric) at exactly x, where the
    /// solver linearised x itself and the problem has no local variables; else empty.
    /// Spares an analysis at x its own linearisation.
    Eigen::MatrixXd normal_at_x;

    /// Converged or Acceptable.
    bool success() const { return termination == Termination::Converged || termination == Termination::Acceptable; }
};

}  // namespace rcal
