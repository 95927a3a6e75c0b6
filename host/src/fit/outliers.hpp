// Gross errors in the calibration poses (issue 16): a tracker that re-locked on the
// wrong reflector, a pose logged before the robot settled, a joint reading that
// belongs to the neighbouring row. A least-squares fit bends to them; this finds them.
//
// The test works on the poses' reduced residuals (calibration_problem.hpp: with errors
// in variables r^ = L^T r, whose covariance is the identity for a clean pose; without,
// the plain weighted residuals), G rows per pose:
//
//  1. A robust M-estimator from the least-squares solution: iteratively reweighted
//     least squares on the same residuals (the ReducedProblem Ipopt solves), each round
//     the weighted Gauss-Newton step with pose weights from the pose's Mahalanobis
//     distance d_k = |r^_k| / s: Huber (w = min(1, c / d)) until the weights settle,
//     then Cauchy (w = 1 / (1 + (d / c)^2)), which gives a gross error practically no
//     weight. c = sqrt(chi2_G(0.95)). The scale s is robust: s^2 = median_k |r^_k|^2 /
//     median(chi2_G), recomputed every round (1 when the sigmas are right). The rounds
//     run on the residuals linearised at a point (r + J dx, exact to far below the
//     noise over such steps) and the residuals are linearised again where that
//     settles, until the settled solution lies within 0.1 um (0.1 urad) of the point,
//     where the linear model is exact to far below a nanometre: two or three
//     evaluations of the problem in all, not two a round.
//  2. At the robust solution each pose's standardised residual with its leverage:
//     t_k = r^_k^T (I - w_k H_kk)^-1 r^_k / s^2, H_kk = J^_k (sum_i w_i J^_i^T J^_i)^-1
//     J^_k^T, which is chi-square with G degrees of freedom for a clean pose (a pose of
//     high leverage pulls the fit towards itself, so its raw residual understates its
//     error; (I - w H)^-1 undoes that). The scale s of this test is the robust one of
//     the same leverage-corrected quantities: s^2 = median_k r^_k^T (I - w_k H_kk)^-1
//     r^_k / median(chi2_G) (the raw residuals' median understates it by the share of
//     the fit the poses carry, much with few poses per parameter). A pose with t_k
//     above the 1 - alpha quantile of chi2_G is a gross error.
//
// The caller removes the flagged poses and refits them out by plain least squares
// (identify.hpp); this file only decides.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "fit/calibration_problem.hpp"
#include "fit/least_squares.hpp"

namespace rcal {

/// The p-quantile of the chi-square distribution with dof >= 1 degrees of freedom,
/// p in (0, 1), to 1e-12 relative (bisection on the series of the incomplete gamma).
double chi2_quantile(int dof, double p);

struct OutlierOptions {
    /// Probability that the test flags a clean pose (per pose): 1e-3, i.e. about one
    /// false alarm per 1000 clean poses when the noise is Gaussian.
    double alpha = 1e-3;
    int max_rounds = 40;  ///< IRLS rounds of each loss
    int threads = 0;      ///< of the assembly (0: every core)
};

/// The verdict on one calibration pose.
struct PoseVerdict {
    double weight = 1.0;        ///< its final Cauchy weight in the robust fit
    double distance = 0.0;      ///< |r^_k| at the robust solution [sigmas]
    double leverage = 0.0;      ///< trace(H_kk): the share of the fit it pulls towards itself
    double standardised = 0.0;  ///< t_k (see the file comment), ~ chi2_G for a clean pose
};

struct OutlierDetection {
    double scale = 1.0;          ///< s: the residuals' robust sigma [in units of the given sigmas]
    double threshold = 0.0;      ///< chi2_G(1 - alpha): t_k above it is a gross error
    int rounds = 0;              ///< IRLS rounds run (both losses)
    bool converged = false;      ///< the weights settled within max_rounds
    int linearisations = 0;      ///< evaluations of the residuals with their Jacobian
    double seconds = 0.0;        ///< wall time of the test itself
    Eigen::VectorXd x;           ///< the robust solution (scaled selected values)
    std::vector<PoseVerdict> poses;  ///< per problem pose
    /// Problem pose indices with t_k > threshold, largest t_k first.
    std::vector<size_t> flagged;
};

/// Runs the robust fit from the least-squares solution x0 (scaled selected values)
/// with joint corrections z0 (pose-major, or empty) and tests every pose (see the file
/// comment). problem must validate (ComputeError otherwise, or when the residuals
/// cannot be evaluated). Cost: a few evaluations of the problem with Jacobians (one per
/// linearisation, at most 8), O(poses G m) a round and O(poses G m^2) a normal
/// matrix (once per loss and linearisation, and when the weights move by more than
/// 0.05 from those it was built with); memory: the poses' dense Jacobian.
OutlierDetection detect_outliers(const CalibrationProblem& problem, const Eigen::VectorXd& x0,
                                 const Eigen::VectorXd& z0, const OutlierOptions& options);

}  // namespace rcal
