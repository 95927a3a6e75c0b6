#include "fit/prediction.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "model/identifiability.hpp"
#include "rcal/rcal_kinematics.h"
#include "util/errors.hpp"

namespace rcal {

namespace {

constexpr int kNodes = 32;  ///< Gauss-Legendre nodes in cos(theta) and in phi

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the Chebyshev guess).
void gauss_legendre(const int n, std::vector<double>& x, std::vector<double>& w)
{
    x.assign(static_cast<size_t>(n), 0.0);
    w.assign(static_cast<size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
        double t = std::cos(M_PI * (i + 0.75) / (n + 0.5));
        double dp = 1.0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0;
            double p1 = t;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (t * p1 - p0) / (t * t - 1.0);
            const double step = p1 / dp;
            t -= step;
            if (std::abs(step) < 1e-15) {
                break;
            }
        }
        x[static_cast<size_t>(i)] = t;
        w[static_cast<size_t>(i)] = 2.0 / ((1.0 - t * t) * dp * dp);
    }
}

}  // namespace

double expected_norm(const Eigen::Matrix3d& S)
{
    // The sphere mean of sqrt(u^T S u) in S's eigenbasis is 8 times the octant's, where
    // f = sqrt(l0 (1 - t^2) cos^2 phi + l1 (1 - t^2) sin^2 phi + l2 t^2) (t = cos theta
    // in [0, 1], phi in [0, pi / 2], area element dt dphi) is smooth: Gauss-Legendre in
    // both, the largest eigenvalue l2 on the pole (exact for rank one).
    static const auto rule = [] {
        std::vector<double> x;
        std::vector<double> w;
        gauss_legendre(kNodes, x, w);
        return std::make_pair(x, w);
    }();
    const std::vector<double>& x = rule.first;
    const std::vector<double>& w = rule.second;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
    const Eigen::Vector3d l = eig.eigenvalues().cwiseMax(0.0);
    double sum = 0.0;
    for (size_t i = 0; i < x.size(); ++i) {
        const double t = 0.5 * (x[i] + 1.0);  // [0, 1]
        const double s2 = 1.0 - t * t;
        for (size_t j = 0; j < x.size(); ++j) {
            const double phi = 0.25 * M_PI * (x[j] + 1.0);  // [0, pi / 2]
            const double c = std::cos(phi);
            const double s = std::sin(phi);
            sum += w[i] * w[j] * std::sqrt(l[0] * s2 * c * c + l[1] * s2 * s * s + l[2] * t * t);
        }
    }
    // dt dphi = (1/2)(pi/4) dx dy; the octant's area is pi / 2.
    const double mean = sum * 0.5 * 0.25 * M_PI / (0.5 * M_PI);
    return 2.0 * std::sqrt(2.0 / M_PI) * mean;
}

PositionPrediction predict_position_error(const ErrorModel& model, const Eigen::VectorXd& delta,
                                          const std::vector<int>& selected, const Eigen::MatrixXd& covariance,
                                          const std::vector<Eigen::VectorXd>& configurations,
                                          const PredictionNoise& noise)
{
    const int N = static_cast<int>(model.params.size());
    const auto p = static_cast<Eigen::Index>(selected.size());
    if (covariance.rows() != p || covariance.cols() != p || !covariance.allFinite()) {
        throw UsageError("prediction: the covariance must be finite and " + std::to_string(p) + " x " +
                         std::to_string(p));
    }
    if (delta.size() != 0 && delta.size() != N) {
        throw UsageError("prediction: delta must have " + std::to_string(N) + " entries");
    }
    for (const int k : selected) {
        if (k < 0 || k >= N) {
            throw UsageError("prediction: parameter index " + std::to_string(k) + " out of range");
        }
    }
    const ParamFrames frames = param_frames(model.chain, N, 3, delta);
    rcal_data_t data;
    rcal_data_init(&data, &frames.model);
    const int n = model.chain.joint_count();
    PositionPrediction out;
    const auto count = static_cast<Eigen::Index>(configurations.size());
    out.rms.resize(count);
    out.expected.resize(count);
    std::vector<double> rows(static_cast<size_t>(3 * N));
    Eigen::MatrixXd P(3, p);
    for (Eigen::Index c = 0; c < count; ++c) {
        const Eigen::VectorXd& q = configurations[static_cast<size_t>(c)];
        if (q.size() != n || !q.allFinite()) {
            throw UsageError("prediction: configuration " + std::to_string(c + 1) + " must have " +
                             std::to_string(n) + " finite joint values");
        }
        rcal_real_t qa[RCAL_MAX_JOINTS] = {};
        for (int i = 0; i < n; ++i) {
            qa[i] = q[i];
        }
        if (rcal_compute_fk(&frames.model, &data, qa) != RCAL_OK) {
            throw ComputeError("prediction: the forward kinematics fails at configuration " + std::to_string(c + 1));
        }
        identification_rows(frames, data, rows.data());
        for (int r = 0; r < 3; ++r) {
            for (Eigen::Index j = 0; j < p; ++j) {
                P(r, j) = rows[static_cast<size_t>(r * N + selected[static_cast<size_t>(j)])];
            }
        }
        Eigen::Matrix3d S = P * covariance * P.transpose();
        S = 0.5 * (S + S.transpose());
        S.diagonal().array() += noise.position * noise.position;
        out.rms[c] = std::sqrt(std::max(0.0, S.trace()));
        out.expected[c] = expected_norm(S);
    }
    if (count > 0) {
        out.mean = out.expected.mean();
        std::vector<double> sorted(out.expected.data(), out.expected.data() + count);
        std::sort(sorted.begin(), sorted.end());
        const auto rank = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(count)));
        out.p95 = sorted[std::max<size_t>(rank, 1) - 1];
    }
    return out;
}

}  // namespace rcal
