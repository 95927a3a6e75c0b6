#include "fit/outliers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "util/errors.hpp"

namespace rcal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The chi-square distribution function: the regularised lower incomplete gamma
// P(dof / 2, x / 2) by its power series (Abramowitz & Stegun 6.5.29), which converges
// for every x; the terms fall below 1e-17 of the sum within a few hundred for the x
// the test meets (under 100).
double chi2_cdf(const int dof, const double x)
{
    if (!(x > 0.0)) {
        return 0.0;
    }
    const double a = 0.5 * dof;
    const double h = 0.5 * x;
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 2000 && term > 1e-17 * sum; ++n) {
        term *= h / (a + n);
        sum += term;
    }
    return std::min(1.0, std::exp(a * std::log(h) - h - std::lgamma(a)) * sum);
}

double median(std::vector<double> v)
{
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    if (v.size() % 2 == 1) {
        return *mid;
    }
    return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

enum class Loss { Huber, Cauchy };

double weight_of(const Loss loss, const double d, const double c)
{
    if (loss == Loss::Huber) {
        return d <= c ? 1.0 : c / d;
    }
    const double u = d / c;
    return 1.0 / (1.0 + u * u);
}

// The dense m x m Gauss-Newton matrix from the lower-triangle triplets.
Eigen::MatrixXd dense_hessian(const std::vector<int>& rows, const std::vector<int>& cols,
                              const std::vector<double>& values, const int m)
{
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(m, m);
    for (size_t e = 0; e < values.size(); ++e) {
        N(rows[e], cols[e]) = values[e];
        N(cols[e], rows[e]) = values[e];
    }
    return N;
}

}  // namespace

double chi2_quantile(const int dof, const double p)
{
    // Bisection on the distribution function: it is increasing, and the quantile lies
    // within [0, hi] once chi2_cdf(hi) >= p.
    double lo = 0.0;
    double hi = 2.0 * dof + 10.0;
    while (chi2_cdf(dof, hi) < p && hi < 1e6) {
        hi *= 2.0;
    }
    for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        (chi2_cdf(dof, mid) < p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

WeightedProblem::WeightedProblem(const LeastSquaresProblem& inner)
    : inner_(inner),
      weight_(inner.spec().block_count(), 1.0),
      sqrt_weight_(inner.spec().block_count(), 1.0),
      norm2_(inner.spec().block_count(), 0.0)
{
}

void WeightedProblem::set_weights(const std::vector<double>& w)
{
    weight_ = w;
    for (size_t b = 0; b < w.size(); ++b) {
        sqrt_weight_[b] = std::sqrt(std::max(0.0, w[b]));
    }
}

bool WeightedProblem::evaluate_block(const size_t b, const double* x, double* residuals, double* jacobian) const
{
    if (!inner_.evaluate_block(b, x, residuals, jacobian)) {
        return false;
    }
    const LeastSquaresSpec& s = inner_.spec();
    const int rows = s.block_rows(b);
    double n2 = 0.0;
    const double sw = sqrt_weight_[b];
    for (int i = 0; i < rows; ++i) {
        n2 += residuals[i] * residuals[i];
        residuals[i] *= sw;
    }
    norm2_[b] = n2;
    if (jacobian != nullptr) {
        const int entries = rows * s.block_width(b);
        for (int i = 0; i < entries; ++i) {
            jacobian[i] *= sw;
        }
    }
    return true;
}

OutlierDetection detect_outliers(const CalibrationProblem& problem, const Eigen::VectorXd& x0,
                                 const Eigen::VectorXd& z0, const OutlierOptions& options)
{
    std::string why;
    if (!problem.validate(&why)) {
        throw ComputeError("calibration problem: " + why);
    }
    const int m = problem.parameters();
    const int G = problem.G();
    const size_t K = problem.poses.size();
    if (x0.size() != m) {
        throw ComputeError("outlier test: the start has the wrong size");
    }
    const ReducedProblem rp(problem);
    rp.set_joint_corrections(z0);
    WeightedProblem wp(rp);
    const GaussNewton gn(wp, options.threads);
    const size_t nnz = gn.hessian_nonzeros();
    std::vector<int> hr(nnz);
    std::vector<int> hc(nnz);
    std::vector<double> hv(nnz);
    gn.hessian_structure(hr.data(), hc.data());
    std::vector<double> grad(static_cast<size_t>(m));
    const LeastSquaresSpec& spec = rp.spec();

    OutlierDetection out;
    const double c = std::sqrt(chi2_quantile(G, 0.95));
    const double chi2_median = chi2_quantile(G, 0.5);
    Eigen::VectorXd x = x0;
    std::vector<double> w(K, 1.0);
    std::vector<double> previous(K, 1.0);
    double s2 = 1.0;
    double cost = 0.0;
    // Residuals at x, the robust scale and the weights of the loss there.
    const auto reweight = [&](const Loss loss) {
        wp.set_weights(std::vector<double>(K, 1.0));
        if (!gn.cost(x.data(), &cost)) {
            throw ComputeError("outlier test: the residuals cannot be evaluated");
        }
        s2 = std::max(median(wp.norm2()) / chi2_median, 1e-300);
        for (size_t k = 0; k < K; ++k) {
            w[k] = weight_of(loss, std::sqrt(wp.norm2()[k] / s2), c);
        }
    };
    for (const Loss loss : {Loss::Huber, Loss::Cauchy}) {
        bool settled = false;
        for (int round = 0; round < options.max_rounds && !settled; ++round) {
            reweight(loss);
            double change = 0.0;
            for (size_t k = 0; k < K; ++k) {
                change = std::max(change, std::abs(w[k] - previous[k]));
            }
            previous = w;
            wp.set_weights(w);
            if (!gn.linearize(x.data(), &cost, grad.data(), hv.data())) {
                throw ComputeError("outlier test: the residuals cannot be evaluated");
            }
            const Eigen::MatrixXd N = dense_hessian(hr, hc, hv, m);
            const Eigen::VectorXd dx = N.ldlt().solve(-Eigen::Map<const Eigen::VectorXd>(grad.data(), m));
            if (!dx.allFinite()) {
                break;
            }
            x = (x + dx).cwiseMax(spec.lower.head(m)).cwiseMin(spec.upper.head(m));
            ++out.rounds;
            // Settled: no weight moves by 1e-3 and the step is under 1e-6 scaled units
            // (a nanometre, a nanoradian).
            settled = round > 0 && change < 1e-3 && dx.lpNorm<Eigen::Infinity>() < 1e-6;
        }
        out.converged = settled;
    }
    reweight(Loss::Cauchy);
    out.scale = std::sqrt(s2);
    out.x = x;
    out.threshold = chi2_quantile(G, 1.0 - options.alpha);

    // The blocks at the robust solution, unweighted: r^_k, J^_k; the weighted normal
    // matrix, then each pose's leverage and standardised residual.
    if (!rp.prepare(x.data())) {
        throw ComputeError("outlier test: the residuals cannot be evaluated at the robust solution");
    }
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    std::vector<RowMajor> J(K, RowMajor(G, m));
    std::vector<Eigen::VectorXd> r(K, Eigen::VectorXd(G));
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(m, m);
    for (size_t k = 0; k < K; ++k) {
        if (!rp.evaluate_block(k, x.data(), r[k].data(), J[k].data())) {
            throw ComputeError("outlier test: the residuals cannot be evaluated at the robust solution");
        }
        N.noalias() += w[k] * J[k].transpose() * J[k];
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
    out.poses.resize(K);
    std::vector<double> q(K, kNaN);  // r^_k^T (I - w_k H_kk)^-1 r^_k: s^2 chi2_G for a clean pose
    for (size_t k = 0; k < K; ++k) {
        const Eigen::MatrixXd H = J[k] * ldlt.solve(J[k].transpose());
        const Eigen::MatrixXd V = Eigen::MatrixXd::Identity(G, G) - w[k] * H;
        PoseVerdict& v = out.poses[k];
        v.weight = w[k];
        v.distance = r[k].norm();
        v.leverage = H.trace();
        // I - w H is positive definite for any pose that leaves the fit determined; a
        // pose the fit rests on alone (V singular) cannot be tested.
        const Eigen::LDLT<Eigen::MatrixXd> vf(V);
        const double t = r[k].dot(vf.solve(r[k]));
        q[k] = std::isfinite(t) && vf.isPositive() ? t : kNaN;
    }
    // The test's scale from the same leverage-corrected quantities: the raw residuals'
    // median understates s^2 by the share of the fit each pose carries (sum_k trace
    // H_kk = the parameters), so with few poses per parameter (a planned campaign of
    // 30 poses for 25 parameters) every pose would look large by that factor.
    std::vector<double> testable;
    for (const double t : q) {
        if (!std::isnan(t)) {
            testable.push_back(t);
        }
    }
    if (!testable.empty()) {
        s2 = std::max(median(testable) / chi2_median, 1e-300);
        out.scale = std::sqrt(s2);
    }
    for (size_t k = 0; k < K; ++k) {
        PoseVerdict& v = out.poses[k];
        v.standardised = std::isnan(q[k]) ? kNaN : q[k] / s2;
        if (v.standardised > out.threshold) {
            out.flagged.push_back(k);
        }
    }
    std::sort(out.flagged.begin(), out.flagged.end(), [&out](const size_t a, const size_t b) {
        return out.poses[a].standardised > out.poses[b].standardised;
    });
    return out;
}

}  // namespace rcal
