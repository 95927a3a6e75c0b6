#include "fit/prediction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>

#include "util/errors.hpp"

namespace rcal {

double expected_norm(const Eigen::Vector3d& eigenvalues)
{
    const Eigen::Vector3d l = eigenvalues.cwiseMax(0.0);
    const double trace = l.sum();
    if (!(trace > 0.0)) {
        return 0.0;
    }
    // t = exp(u) / trace, t^(-3/2) dt = t^(-1/2) du; the integrand decays as exp(-|u|/2)
    // both ways and is analytic in a strip of half-width pi, so the trapezoid rule with
    // step 0.5 over |u| <= 60 is exact to rounding (truncation ~ 4 exp(-30)).
    constexpr double kStep = 0.5;
    constexpr int kHalf = 120;
    double sum = 0.0;
    for (int i = -kHalf; i <= kHalf; ++i) {
        const double t = std::exp(kStep * i) / trace;
        const double log_prod = std::log1p(2.0 * l[0] * t) + std::log1p(2.0 * l[1] * t) + std::log1p(2.0 * l[2] * t);
        sum += -std::expm1(-0.5 * log_prod) / std::sqrt(t);
    }
    constexpr double kPi = 3.14159265358979323846;
    return kStep * sum / (2.0 * std::sqrt(kPi));
}

PositionPrediction predict_position_error(const ErrorModel& model, const Eigen::VectorXd& delta,
                                          const std::vector<int>& selected, const Eigen::MatrixXd& covariance,
                                          const std::vector<Eigen::VectorXd>& configurations,
                                          const PredictionNoise& noise)
{
    const auto N = static_cast<Eigen::Index>(model.params.size());
    const auto m = static_cast<Eigen::Index>(selected.size());
    const int n = model.chain.joint_count();
    if (delta.size() != 0 && delta.size() != N) {
        throw UsageError("predict_position_error: delta has " + std::to_string(delta.size()) + " entries, the model " +
                         std::to_string(N) + " parameters");
    }
    if (covariance.rows() != m || covariance.cols() != m) {
        throw UsageError("predict_position_error: the covariance is " + std::to_string(covariance.rows()) + " x " +
                         std::to_string(covariance.cols()) + ", " + std::to_string(m) + " parameters are selected");
    }
    if (!covariance.allFinite()) {
        throw UsageError("predict_position_error: the covariance is not finite");
    }
    for (const int j : selected) {
        if (j < 0 || j >= N) {
            throw UsageError("predict_position_error: selected parameter " + std::to_string(j) + " is not in the model");
        }
    }
    if (noise.joints.size() != 0 && noise.joints.size() != n) {
        throw UsageError("predict_position_error: joint noise for " + std::to_string(noise.joints.size()) +
                         " joints, the chain has " + std::to_string(n));
    }
    if (!noise.position_covariance.empty() && noise.position_covariance.size() != configurations.size()) {
        throw UsageError("predict_position_error: " + std::to_string(noise.position_covariance.size()) +
                         " point covariances for " + std::to_string(configurations.size()) + " configurations");
    }
    const ParamFrames frames = model_frames(model, delta);
    rcal_data_t data;
    rcal_data_init(&data, &frames.model);
    const int G = model.G;
    std::vector<double> rows(static_cast<size_t>(G * N));
    Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, m);
    PositionPrediction out;
    const auto K = static_cast<Eigen::Index>(configurations.size());
    out.rms.resize(K);
    out.expected.resize(K);
    for (Eigen::Index k = 0; k < K; ++k) {
        const Eigen::VectorXd& q = configurations[static_cast<size_t>(k)];
        if (q.size() != n || !q.allFinite()) {
            throw UsageError("predict_position_error: configuration " + std::to_string(k + 1) +
                             " is not " + std::to_string(n) + " finite joint values");
        }
        rcal_real_t qr[RCAL_MAX_JOINTS];
        for (int i = 0; i < n; ++i) {
            qr[i] = static_cast<rcal_real_t>(q[i]);
        }
        const bool joints = noise.joints.size() != 0;
        const rcal_status_t st =
            joints ? rcal_compute_jacobian(&frames.model, &data, qr) : rcal_compute_fk(&frames.model, &data, qr);
        if (st != RCAL_OK) {
            throw ComputeError("predict_position_error: the chain cannot be evaluated at configuration " +
                               std::to_string(k + 1));
        }
        identification_rows(model, frames, data, rows.data());
        for (Eigen::Index a = 0; a < m; ++a) {
            const auto c = static_cast<size_t>(selected[static_cast<size_t>(a)]);
            for (int r = 0; r < 3; ++r) {
                J(r, a) = rows[static_cast<size_t>(r) * static_cast<size_t>(N) + c];
            }
        }
        Eigen::Matrix3d S = J * covariance * J.transpose();
        if (noise.position_covariance.empty()) {
            S.diagonal().array() += noise.position * noise.position;
        } else {
            S += noise.position_covariance[static_cast<size_t>(k)];
        }
        if (joints) {
            for (int i = 0; i < n; ++i) {
                Eigen::Vector3d v;
                for (int r = 0; r < 3; ++r) {
                    v[r] = static_cast<double>(data.world_J_tool[r * RCAL_JACOBIAN_STRIDE + i]);
                }
                S += noise.joints[i] * noise.joints[i] * v * v.transpose();
            }
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
        out.rms[k] = std::sqrt(std::max(0.0, S.trace()));
        out.expected[k] = expected_norm(es.eigenvalues());
    }
    if (K == 0) {
        out.mean = out.p95 = std::numeric_limits<double>::quiet_NaN();
        return out;
    }
    out.mean = out.expected.mean();
    out.p95 = nearest_rank_p95(std::vector<double>(out.expected.data(), out.expected.data() + K));
    return out;
}

double nearest_rank_p95(std::vector<double> values)
{
    if (values.empty()) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    std::sort(values.begin(), values.end());
    const auto rank = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(values.size())));
    return values[std::max<size_t>(rank, 1) - 1];
}

}  // namespace rcal
