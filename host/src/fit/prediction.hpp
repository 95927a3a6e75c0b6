// The position error a parameter covariance predicts at given joint configurations:
// the uncertainty of an identification carried to the tool point (issue 16 item 2),
// and the same computation before measuring (issue 15's planner) from a covariance
// built from an information matrix alone.
//
// At configuration q the tool point moves by J(q) d for small parameter errors d,
// J(q) the position rows (0-2) of the identification Jacobian (Eq. 26-31,
// identification_rows) of the selected parameters at the linearisation point. With
// d ~ N(0, C) and, optionally, the measurement's own noise, the predicted error is
//     e(q) ~ N(0, S(q)),  S(q) = J(q) C J(q)^T + sigma_p^2 I + J_q(q) diag(sigma_j^2) J_q(q)^T
// (J_q the firmware's geometric Jacobian's position rows: the encoder noise carried to
// the tool point). Per configuration: the rms error sqrt(trace S) and the expected
// error E|e|, computed exactly (not sampled) from the eigenvalues l_i of S by
//     E|e| = 1 / (2 sqrt(pi)) * Int_0^inf (1 - prod_i (1 + 2 l_i t)^(-1/2)) t^(-3/2) dt,
// (the Laplace transform of |e|^2 = sum_i l_i chi2_1 in the identity
// sqrt(x) = 1 / (2 sqrt(pi)) Int (1 - exp(-t x)) t^(-3/2) dt), a smooth integrand on a
// logarithmic grid. Summary: the mean and the 95th percentile of E|e| over the
// configurations, comparable to the mean position error a set of control poses shows
// (Tables 4-7).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "model/error_model.hpp"

namespace rcal {

/// Noise of a measurement added to the parameters' part (0: the parameters alone).
struct PredictionNoise {
    double position = 0.0;  ///< per coordinate of the tool point [m]
    /// Per configuration, the point's own 3x3 covariance [m^2] (a laser tracker,
    /// instrument.hpp) instead of position: empty, or one per configuration.
    std::vector<Eigen::Matrix3d> position_covariance;
    /// Per joint [rad | m] (empty: none): the encoders' noise carried to the tool.
    Eigen::VectorXd joints;
};

struct PositionPrediction {
    Eigen::VectorXd rms;       ///< per configuration sqrt(trace S) [m]
    Eigen::VectorXd expected;  ///< per configuration E|e| [m]
    double mean = 0.0;         ///< mean of expected over the configurations [m]
    double p95 = 0.0;          ///< 95th percentile of expected (nearest rank) [m]
};

/// Predicts the tool point's position error at configurations (joint values [SI],
/// model.chain's joint count each) for parameter errors distributed as
/// N(0, covariance) about delta.
///   model       the error model whose parameters are meant;
///   delta       every parameter's error at the linearisation point (model.params.size()
///               long, or empty for the nominal robot) [SI];
///   selected    the parameters the covariance is of (indices into model.params);
///   covariance  selected.size() square, symmetric positive semidefinite, SI (m^2,
///               rad^2, m rad);
///   noise       the measurement's noise, added to S (default none).
/// Throws UsageError on mismatched sizes, a non-finite covariance or joint values, and
/// ComputeError if the chain cannot be compiled or evaluated. Cost: one FK and
/// identification rows per configuration, a 3x3 eigen-decomposition and a 241-point
/// quadrature; no sampling, so the same input gives the same numbers everywhere.
PositionPrediction predict_position_error(const ErrorModel& model, const Eigen::VectorXd& delta,
                                          const std::vector<int>& selected, const Eigen::MatrixXd& covariance,
                                          const std::vector<Eigen::VectorXd>& configurations,
                                          const PredictionNoise& noise = {});

/// The nearest-rank 95th percentile of values (the smallest value with at least 95% of
/// them at or below it); NaN for none. PositionPrediction::p95 is this of expected.
double nearest_rank_p95(std::vector<double> values);

/// E|e| for e ~ N(0, S), S given by its eigenvalues (clamped at 0) [same unit^2]; the
/// quadrature above. Exact at sqrt(2/pi) s for one nonzero eigenvalue s^2 and
/// 2 sqrt(2/pi) s for three equal ones (to about 1e-10 relative).
double expected_norm(const Eigen::Vector3d& eigenvalues);

}  // namespace rcal
