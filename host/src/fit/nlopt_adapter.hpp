// Derivative-free minimisation with NLopt: the chapter's 'amoeba' (Sec. 3.4; Nelder-
// Mead on E_op) uses NLopt's LN_NELDERMEAD, a well-kept implementation of the
// simplex method with bound constraints. The only file that includes NLopt.
#pragma once

#include <functional>
#include <string>

#include <Eigen/Core>

#include "fit/solve_report.hpp"

namespace rcal {

struct NelderMeadOptions {
    Eigen::VectorXd lower;         ///< empty (unbounded) or n entries; -infinity allowed
    Eigen::VectorXd upper;         ///< empty (unbounded) or n entries; +infinity allowed
    Eigen::VectorXd initial_step;  ///< empty (NLopt's choice) or n non-zero entries: the first simplex's size
    double xtol_rel = 1e-10;       ///< stop when a step changes every x_i by less than xtol_rel |x_i|
    double xtol_abs = 0.0;         ///< ... or by less than this (0: off)
    double ftol_rel = 1e-12;       ///< stop when f changes by less than ftol_rel |f|
    double ftol_abs = 0.0;         ///< ... or by less than this (0: off)
    int max_evaluations = 100000;  ///< 0: no limit
    double max_seconds = 0.0;      ///< 0: no limit

    /// Checks sizes against n and the numbers; false with the reason in *why.
    bool validate(Eigen::Index n, std::string* why) const;
};

/// The function to minimise; a NaN result counts as +infinity (a point to avoid).
using ObjectiveFunction = std::function<double(const Eigen::VectorXd& x)>;

/// Minimises f from start (inside the bounds) by Nelder-Mead.
/// Returns the report: termination (tolerance reached = Converged, evaluation or time
/// limit = MaxIterations / MaxTime), NLopt's result in the message, evaluations (also
/// as iterations), f at start and at the returned x, wall time, and x. Invalid options
/// or a start outside the bounds give Termination::Failure and x empty. An exception
/// thrown by f stops the search and propagates.
SolveReport minimize_nelder_mead(const ObjectiveFunction& f, const Eigen::VectorXd& start,
                                 const NelderMeadOptions& options);

}  // namespace rcal
