// Ipopt on a sparse least-squares problem (least_squares.hpp). The only file that
// includes Ipopt: its TNLP subclass only translates (variables and bounds, the cost,
// the exact gradient J^T r, the Gauss-Newton Hessian J^T J in lower-triangular sparse
// triplets; no constraints), so the problem can be tested, and the solver swapped,
// without it.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "fit/least_squares.hpp"
#include "fit/solve_report.hpp"

namespace rcal {

/// What the per-iteration callback sees.
struct IterationInfo {
    int iteration = 0;
    double cost = 0.0;                ///< objective 0.5 |r|^2 (+ prior) at the iterate
    double dual_infeasibility = 0.0;  ///< Ipopt's inf_du: max-norm of the (scaled) optimality error
    double step = 0.0;                ///< max-norm of the last step (0 at iteration 0)
    double seconds = 0.0;             ///< wall time since the solve started
};

/// One line for stderr: "ipopt  iter   3  cost 1.234567e-05  inf_du 1.2e-09  step 3.4e-06  0.012 s".
std::string format_progress(const IterationInfo& info);

struct IpoptOptions {
    int max_iterations = 100;
    double tolerance = 1e-10;             ///< Ipopt "tol": convergence of the scaled optimality error
    double acceptable_tolerance = 1e-6;   ///< Ipopt "acceptable_tol"
    /// Converged also when an iteration lowers the cost by less than cost_tolerance
    /// times the cost while the optimality error is within acceptable_tolerance: beyond
    /// that the cost cannot verify a step in double precision (large problems would
    /// otherwise stall in Ipopt's line search). 0 turns this test off.
    double cost_tolerance = 1e-12;
    /// Converged also when the iteration's cost decrease d_k, extrapolated one
    /// iteration further at the rate of the last two (d_k^2 / d_k-1), is below
    /// extrapolated_tolerance times the cost while that rate is below 1e-3 (fast,
    /// Gauss-Newton-like convergence). The next step would then change the cost by
    /// less than the evaluation resolves: a residual of a point measured to 50 um on a
    /// 1 m lever carries 1e-12 of rounding, so the last Gauss-Newton step of a large
    /// calibration is often below it, and Ipopt's line search would reject it over and
    /// over. 0 (the default) turns this test off.
    double extrapolated_tolerance = 0.0;
    double max_seconds = 0.0;             ///< wall-clock limit (0: none); ends with Termination::MaxTime
    int threads = 0;                      ///< threads for assembling J^T J (0: every core)
    bool verbose = false;                 ///< Ipopt's banner and iteration log, on stderr
    /// Called after every iteration; return false to stop (Termination::UserStop).
    std::function<bool(const IterationInfo&)> on_iteration;
    /// Further Ipopt options by name and value text (e.g. {"mumps_pivot_order", "0"}),
    /// applied last; an unknown name or a bad value makes the solve a Failure.
    std::vector<std::pair<std::string, std::string>> ipopt_options;

    /// Checks the numbers; false with the reason in *why.
    bool validate(std::string* why) const;
};

/// Minimises 0.5 |r(x)|^2 (+ prior) within the bounds, from spec().start.
/// Nothing goes to stdout; without verbose nothing at all is printed.
/// Returns the report: termination kind and Ipopt's status in the message, iterations,
/// initial and final cost, wall time and the part spent evaluating, and x (the last
/// iterate, bounds honoured). An invalid spec or options give Termination::Failure
/// with the reason and x empty. Exceptions thrown by the problem propagate.
/// Cost per iteration: one GaussNewton::linearize (threaded) plus Ipopt's sparse
/// factorisation of the KKT matrix (MUMPS); memory O(nnz(J^T J)).
SolveReport solve_with_ipopt(const LeastSquaresProblem& problem, const IpoptOptions& options);

}  // namespace rcal
