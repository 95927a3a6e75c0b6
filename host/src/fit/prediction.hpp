// The position error a parameter covariance predicts at given joint configurations:
// the uncertainty of an identification carried to the tool point. The planner
// (plan/) predicts with it before measuring, from the covariance M^-1 of the
// information matrix of the planned poses.
//
// At configuration q the tool point moves by P(q) d for small parameter errors d,
// P(q) the position rows (0-2) of the identification Jacobian (Eq. 26-31,
// identification_rows) of the selected parameters. With d ~ N(0, C) the error
// e(q) = P d ~ N(0, S), S = P C P^T + sigma_p^2 I (the measurement's own noise, 0 by
// default). Per configuration the rms error sqrt(trace S) and the expected error
// E|e|, exactly: with e = S^1/2 z, z standard normal, z = r u with r and u independent
// (r ~ chi_3, E r = 2 sqrt(2 / pi); u uniform on the unit sphere), so
//     E|e| = 2 sqrt(2 / pi) * mean over the sphere of sqrt(u^T S u),
// the sphere mean in S's eigenbasis over one octant (where the integrand is smooth),
// by Gauss-Legendre in cos(theta) and in phi, 32 nodes each, the largest eigenvalue
// on the pole. Summary: the mean and the 95th
// percentile of E|e| over the configurations, comparable with the mean position error
// of a set of control poses (Tables 4-7).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "model/error_model.hpp"

namespace rcal {

/// Noise of a measurement added to the parameters' part (0: the parameters alone).
struct PredictionNoise {
    double position = 0.0;  ///< per coordinate of the tool point [m]
};

struct PositionPrediction {
    Eigen::VectorXd rms;       ///< per configuration sqrt(trace S) [m]
    Eigen::VectorXd expected;  ///< per configuration E|e| [m]
    double mean = 0.0;         ///< mean of expected over the configurations [m]
    double p95 = 0.0;          ///< 95th percentile of expected (nearest rank) [m]
};

/// Predicts the tool point's position error at configurations (joint values [SI],
/// model.chain's joint count each) for parameter errors distributed as N(0,
/// covariance) about delta: model the error model; delta every parameter's error at
/// the linearisation point (model.params.size() long, or empty: nominal) [SI];
/// selected the parameters the covariance is of (indices into model.params);
/// covariance selected.size() square, symmetric positive semidefinite, SI (m^2, rad^2,
/// m rad). Throws UsageError on mismatched sizes or non-finite input, ComputeError if
/// the chain cannot be evaluated. Deterministic (no sampling).
PositionPrediction predict_position_error(const ErrorModel& model, const Eigen::VectorXd& delta,
                                          const std::vector<int>& selected, const Eigen::MatrixXd& covariance,
                                          const std::vector<Eigen::VectorXd>& configurations,
                                          const PredictionNoise& noise = {});

/// E|e| for e ~ N(0, S), S symmetric positive semidefinite 3 x 3 [unit^2]; the sphere
/// rule above: sqrt(2 / pi) s for S = diag(s^2, 0, 0), 2 sqrt(2 / pi) s for s^2 I.
double expected_norm(const Eigen::Matrix3d& S);

}  // namespace rcal
