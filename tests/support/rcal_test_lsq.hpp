// Least-squares test problems with known solutions, shared by the host tests of
// least_squares and of the solver adapters, and a Gauss-Newton solver in plain Eigen
// (its own assembly, its own sparse LDL^T) that serves as their independent
// reference. Include before rcal_test.h.
#pragma once

#include <cmath>
#include <algorithm>
#include <functional>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "fit/least_squares.hpp"
#include "util/random.hpp"

namespace rcal_test {

/// A problem whose blocks are evaluated by a function (analytic Jacobians).
class FnProblem : public rcal::LeastSquaresProblem {
public:
    using Eval = std::function<void(size_t b, const double* x, double* r, double* J)>;
    FnProblem(rcal::LeastSquaresSpec spec, Eval eval) : spec_(std::move(spec)), eval_(std::move(eval)) {}
    const rcal::LeastSquaresSpec& spec() const override { return spec_; }
    rcal::LeastSquaresSpec& mutable_spec() { return spec_; }
    bool evaluate_block(const size_t b, const double* x, double* r, double* J) const override
    {
        eval_(b, x, r, J);
        return std::isfinite(r[0]);
    }

private:
    rcal::LeastSquaresSpec spec_;
    Eval eval_;
};

/// y = p0 exp(p1 t) at 20 points t in [0, 1.9], exact data for p = (2.5, -1.3); one
/// block per point; start (1, 0).
inline FnProblem exponential_fit()
{
    rcal::LeastSquaresSpec s(2);
    for (int i = 0; i < 20; ++i) {
        s.add_block(1, {0, 1});
    }
    s.start << 1.0, 0.0;
    return FnProblem(s, [](const size_t b, const double* x, double* r, double* J) {
        const double t = 0.1 * static_cast<double>(b);
        const double y = 2.5 * std::exp(-1.3 * t);
        const double e = std::exp(x[1] * t);
        r[0] = x[0] * e - y;
        if (J != nullptr) {
            J[0] = e;
            J[1] = x[0] * t * e;
        }
    });
}

/// Rosenbrock as least squares: r = (10 (x1 - x0^2), 1 - x0), minimum (1, 1), start
/// (-1.2, 1).
inline FnProblem rosenbrock()
{
    rcal::LeastSquaresSpec s(2);
    s.add_block(2, {0, 1});
    s.start << -1.2, 1.0;
    return FnProblem(s, [](size_t, const double* x, double* r, double* J) {
        r[0] = 10.0 * (x[1] - x[0] * x[0]);
        r[1] = 1.0 - x[0];
        if (J != nullptr) {
            J[0] = -20.0 * x[0];
            J[1] = 10.0;
            J[2] = -1.0;
            J[3] = 0.0;
        }
    });
}

/// Errors in variables, the arrowhead: globals (a, b, c); block k has 3 residuals
/// a exp(b (t_i + s_k)) + c - y_i at t_i = 0.5 i + 0.002 k and one local s_k with the
/// prior N(0, 0.05^2); every 7th block does without c (a block seeing a subset of the
/// globals). Data from a = 2, b = -0.7, c = 0.3, s_k ~ N(0, 0.05^2), noise 0.01.
class Arrowhead : public rcal::LeastSquaresProblem {
public:
    explicit Arrowhead(const int blocks) : spec_(3)
    {
        rcal::Rng rng(2024);
        for (int k = 0; k < blocks; ++k) {
            const bool with_c = k % 7 != 0;
            const int s = spec_.add_block(3, with_c ? std::vector<int>{0, 1, 2} : std::vector<int>{0, 1}, 1);
            spec_.set_prior(s, 0.0, 0.05);
            const double shift = 0.05 * rng.normal();
            for (int i = 0; i < 3; ++i) {
                const double t = 0.5 * i + 0.002 * k;
                y_.push_back(2.0 * std::exp(-0.7 * (t + shift)) + (with_c ? 0.3 : 0.0) + 0.01 * rng.normal());
            }
        }
        spec_.start.head(3) << 1.8, -0.6, 0.2;
    }
    const rcal::LeastSquaresSpec& spec() const override { return spec_; }
    bool evaluate_block(const size_t k, const double* x, double* r, double* J) const override
    {
        const bool with_c = spec_.block_global_count(k) == 3;
        const double s = x[spec_.local_begin[k]];
        const int w = spec_.block_width(k);
        for (int i = 0; i < 3; ++i) {
            const double t = 0.5 * i + 0.002 * static_cast<double>(k);
            const double e = std::exp(x[1] * (t + s));
            r[i] = x[0] * e + (with_c ? x[2] : 0.0) - y_[3 * k + static_cast<size_t>(i)];
            if (J != nullptr) {
                double* row = J + i * w;
                row[0] = e;
                row[1] = x[0] * (t + s) * e;
                if (with_c) {
                    row[2] = 1.0;
                }
                row[w - 1] = x[0] * x[1] * e;
            }
        }
        return true;
    }

private:
    rcal::LeastSquaresSpec spec_;
    std::vector<double> y_;
};

/// Sparse globals: 8 globals, block k sees only two of them, g = k mod 8 and
/// h = (k + 3) mod 8, through 2 residuals x_g exp(x_h t_i) + s_k - y_i (t_i = 0.3 i +
/// 0.1) with one local s_k (prior N(0, 0.1^2)). The arrowhead's corner is then sparse.
inline FnProblem sparse_globals(const int blocks)
{
    rcal::LeastSquaresSpec s(8);
    for (int k = 0; k < blocks; ++k) {
        const int g = k % 8;
        const int h = (k + 3) % 8;
        const int local = s.add_block(2, {std::min(g, h), std::max(g, h)}, 1);
        s.set_prior(local, 0.0, 0.1);
    }
    for (int v = 0; v < 8; ++v) {
        s.start[v] = 0.5 + 0.1 * v;
    }
    return FnProblem(s, [](const size_t b, const double* x, double* r, double* J) {
        const auto k = static_cast<int>(b);
        const int g = k % 8;
        const int h = (k + 3) % 8;
        const double sk = x[8 + k];
        for (int i = 0; i < 2; ++i) {
            const double t = 0.3 * i + 0.1;
            const double e = std::exp(x[h] * t);
            r[i] = x[g] * e + sk - (1.0 + 0.01 * ((k * 7 + i) % 5));
            if (J != nullptr) {
                const double dg = e;
                const double dh = x[g] * t * e;
                J[3 * i + 0] = g < h ? dg : dh;  // columns in increasing global order
                J[3 * i + 1] = g < h ? dh : dg;
                J[3 * i + 2] = 1.0;
            }
        }
    });
}

/// The whole problem as a residual vector and a Jacobian (prior rows appended in
/// variable order), built block by block from evaluate_block alone (sparse storage,
/// so the references stay fast under the sanitizers).
inline void reference_system(const rcal::LeastSquaresProblem& p, const Eigen::VectorXd& x, Eigen::VectorXd& r,
                             Eigen::SparseMatrix<double>& J)
{
    const rcal::LeastSquaresSpec& s = p.spec();
    int priors = 0;
    for (Eigen::Index v = 0; v < s.prior_sigma.size(); ++v) {
        priors += std::isfinite(s.prior_sigma[v]) ? 1 : 0;
    }
    r = Eigen::VectorXd::Zero(s.residual_count() + priors);
    std::vector<Eigen::Triplet<double>> t;
    for (size_t b = 0; b < s.block_count(); ++b) {
        const int m = s.block_rows(b);
        const int k = s.block_global_count(b);
        const int w = s.block_width(b);
        std::vector<double> rb(static_cast<size_t>(m));
        std::vector<double> Jb(static_cast<size_t>(m * w));
        p.evaluate_block(b, x.data(), rb.data(), Jb.data());
        for (int i = 0; i < m; ++i) {
            const int row = s.residual_begin[b] + i;
            r[row] = rb[static_cast<size_t>(i)];
            for (int j = 0; j < w; ++j) {
                const int col = j < k ? s.block_globals(b)[j] : s.local_begin[b] + j - k;
                t.emplace_back(row, col, Jb[static_cast<size_t>(i * w + j)]);
            }
        }
    }
    int row = s.residual_count();
    for (Eigen::Index v = 0; v < s.prior_sigma.size(); ++v) {
        if (std::isfinite(s.prior_sigma[v])) {
            r[row] = (x[v] - s.prior_mean[v]) / s.prior_sigma[v];
            t.emplace_back(row, static_cast<int>(v), 1.0 / s.prior_sigma[v]);
            ++row;
        }
    }
    J.resize(r.size(), s.variable_count);
    J.setFromTriplets(t.begin(), t.end());
}

/// Undamped Gauss-Newton on the reference system from the spec's start until the
/// step is below 1e-13 (relative); the reference solution for unbounded problems.
inline Eigen::VectorXd reference_gauss_newton(const rcal::LeastSquaresProblem& p, const int max_iterations = 100)
{
    Eigen::VectorXd x = p.spec().start;
    Eigen::VectorXd r;
    Eigen::SparseMatrix<double> J;
    for (int it = 0; it < max_iterations; ++it) {
        reference_system(p, x, r, J);
        const Eigen::SparseMatrix<double> H = J.transpose() * J;
        const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
        const Eigen::VectorXd dx = ldlt.solve(-(J.transpose() * r));
        x += dx;
        if (dx.norm() <= 1e-13 * (1.0 + x.norm())) {
            break;
        }
    }
    return x;
}

}  // namespace rcal_test
