#include "fit/outliers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>

#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/parallel.hpp"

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

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The poses in fixed slabs of kSlab, each slab's work independent (util/parallel.hpp):
// sums over the slabs are taken in slab order, so the results do not depend on the
// thread count.
constexpr size_t kSlab = 256;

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

OutlierDetection detect_outliers(const CalibrationProblem& problem, const Eigen::VectorXd& x0,
                                 const Eigen::VectorXd& z0, const OutlierOptions& options)
{
    const Clock::time_point t0 = Clock::now();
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
    const GaussNewton gn(rp, options.threads);
    const LeastSquaresSpec& spec = rp.spec();
    const auto rows = static_cast<Eigen::Index>(spec.residual_count());
    const auto KG = static_cast<Eigen::Index>(K) * G;
    if (rows != KG || spec.variable_count != m) {
        throw ComputeError("outlier test: the reduced problem is not G rows per pose over the parameters");
    }
    // The reduced problem's prior on the parameters, if any (diagonal).
    Eigen::VectorXd prior_w = Eigen::VectorXd::Zero(m);
    Eigen::VectorXd prior_mean = Eigen::VectorXd::Zero(m);
    for (Eigen::Index v = 0; v < m && spec.prior_sigma.size() > 0; ++v) {
        if (std::isfinite(spec.prior_sigma[v])) {
            prior_w[v] = 1.0 / (spec.prior_sigma[v] * spec.prior_sigma[v]);
            prior_mean[v] = spec.prior_mean[v];
        }
    }

    OutlierDetection out;
    // The residuals r and Jacobian A at the linearisation point xl.
    RowMajor A(KG, m);
    Eigen::VectorXd r(KG);
    Eigen::VectorXd xl = x0;
    const auto linearise = [&]() {
        ++out.linearisations;
        if (!gn.dense_jacobian(xl.data(), r.data(), A.data())) {
            throw ComputeError("outlier test: the residuals cannot be evaluated");
        }
    };

    const double c = std::sqrt(chi2_quantile(G, 0.95));
    const double chi2_median = chi2_quantile(G, 0.5);
    std::vector<double> w(K, 1.0);
    std::vector<double> previous(K, 1.0);
    std::vector<double> in_N(K, 0.0);  // the weights N was built with
    std::vector<double> norm2(K, 0.0);
    double s2 = 1.0;
    Eigen::VectorXd d = Eigen::VectorXd::Zero(m);  // the step from xl
    Eigen::VectorXd e(KG);
    Eigen::MatrixXd N(m, m);
    Eigen::LDLT<Eigen::MatrixXd> ldlt;
    const size_t slabs = (K + kSlab - 1) / kSlab;
    const auto slab_rows = [&](const size_t sl) {
        const size_t k0 = sl * kSlab;
        return std::make_pair(static_cast<Eigen::Index>(k0) * G,
                              static_cast<Eigen::Index>(std::min(K, k0 + kSlab) - k0) * G);
    };
    std::vector<Eigen::MatrixXd> part(slabs, Eigen::MatrixXd(m, m));
    std::vector<Eigen::VectorXd> part_g(slabs, Eigen::VectorXd(m));
    // The residuals e = r + A d of the linear model at xl + d, the robust scale and the
    // loss's weights there.
    const auto reweight = [&](const Loss loss) {
        parallel_for(slabs, options.threads, [&](const size_t sl, int) {
            const auto [r0, n] = slab_rows(sl);
            e.segment(r0, n).noalias() = A.middleRows(r0, n) * d;
            e.segment(r0, n) += r.segment(r0, n);
            for (Eigen::Index k = r0 / G; k < (r0 + n) / G; ++k) {
                norm2[static_cast<size_t>(k)] = e.segment(k * G, G).squaredNorm();
            }
        });
        s2 = std::max(median(norm2) / chi2_median, 1e-300);
        for (size_t k = 0; k < K; ++k) {
            w[k] = weight_of(loss, std::sqrt(norm2[k] / s2), c);
        }
    };
    // N = A^T W A + the prior (lower triangle): each slab's rows scaled by sqrt(w) in
    // one blocked rank update; poses of weight 0 add nothing.
    const auto weighted_gram = [&]() {
        parallel_for(slabs, options.threads, [&](const size_t sl, int) {
            const auto [r0, n] = slab_rows(sl);
            RowMajor S(n, m);
            Eigen::Index filled = 0;
            for (Eigen::Index k = r0 / G; k < (r0 + n) / G; ++k) {
                const double wk = w[static_cast<size_t>(k)];
                if (wk > 0.0) {
                    S.middleRows(filled, G) = std::sqrt(wk) * A.middleRows(k * G, G);
                    filled += G;
                }
            }
            part[sl].setZero();
            part[sl].selfadjointView<Eigen::Lower>().rankUpdate(S.topRows(filled).transpose());
        });
        N.setZero();
        for (const Eigen::MatrixXd& P : part) {
            N.triangularView<Eigen::Lower>() += P;
        }
        N.diagonal() += prior_w;
    };
    // The weighted gradient A^T W e + the prior's, at the residuals of the last reweight.
    const auto gradient = [&]() {
        parallel_for(slabs, options.threads, [&](const size_t sl, int) {
            const auto [r0, n] = slab_rows(sl);
            Eigen::VectorXd we = e.segment(r0, n);
            for (Eigen::Index k = r0 / G; k < (r0 + n) / G; ++k) {
                we.segment(k * G - r0, G) *= w[static_cast<size_t>(k)];
            }
            part_g[sl].noalias() = A.middleRows(r0, n).transpose() * we;
        });
        Eigen::VectorXd g = prior_w.cwiseProduct(xl + d - prior_mean);
        for (const Eigen::VectorXd& pg : part_g) {
            g += pg;
        }
        return g;
    };
    const auto factor = [&]() {
        weighted_gram();
        ldlt.compute(N.selfadjointView<Eigen::Lower>());
        in_N = w;
    };

    // IRLS (each round the weighted least-squares step with the weights of the
    // residuals there) on the linear model r + A d of the residuals at xl, which holds
    // to far below the noise over the robust fit's steps (parameters move by
    // micrometres to millimetres, the Jacobian varies on the scale of the links); each
    // time the model's solution settles, the residuals are linearised again there,
    // until a settled solution lies within kRelinearise of the point it was
    // linearised at, where the linear model is exact to far below a nanometre: that
    // solution is the robust one. Each round's step
    // uses the exact weighted gradient A^T W e and a normal matrix A'^T W' A' with
    // weights W' within 0.05 of the round's own (rebuilt when any moves further) and
    // A' the Jacobian of this or an earlier linearisation, so the rounds converge to
    // the same fixed point as with A^T W A itself.
    constexpr int kMaxLinearisations = 8;
    // A settled step from xl below this (scaled units: 0.1 um, 0.1 urad) needs no new
    // linearisation: the linear model's residuals at xl + d are then exact to within
    // about |d|^2 / (the links' length), far below a nanometre, and its Jacobian to
    // 1e-4 of itself.
    constexpr double kRelinearise = 1e-4;
    bool settled = false;
    for (int lin = 0; lin < kMaxLinearisations; ++lin) {
        linearise();
        d.setZero();
        const std::vector<Loss> losses = lin == 0 ? std::vector<Loss>{Loss::Huber, Loss::Cauchy}
                                                  : std::vector<Loss>{Loss::Cauchy};
        for (const Loss loss : losses) {
            settled = false;
            for (int round = 0; round < options.max_rounds && !settled; ++round) {
                reweight(loss);
                double change = 0.0;
                double drift = 0.0;
                for (size_t k = 0; k < K; ++k) {
                    change = std::max(change, std::abs(w[k] - previous[k]));
                    drift = std::max(drift, std::abs(w[k] - in_N[k]));
                }
                previous = w;
                if (drift > 0.05) {  // also the first round: N holds no weights yet
                    factor();
                }
                const Eigen::VectorXd step = ldlt.solve(-gradient());
                if (!step.allFinite()) {
                    break;
                }
                const Eigen::VectorXd next =
                    (xl + d + step).cwiseMax(spec.lower.head(m)).cwiseMin(spec.upper.head(m)) - xl;
                const double moved = (next - d).lpNorm<Eigen::Infinity>();
                d = next;
                ++out.rounds;
                // Settled: no weight moves by 1e-3 and the step is under 1e-6 scaled
                // units (a nanometre, a nanoradian).
                settled = round > 0 && change < 1e-3 && moved < 1e-6;
            }
        }
        if (d.lpNorm<Eigen::Infinity>() < kRelinearise) {
            break;  // the linear model at xl holds at xl + d (see kRelinearise)
        }
        xl += d;
        d.setZero();
        if (lin + 1 == kMaxLinearisations) {
            linearise();
        }
        settled = false;
    }
    out.converged = settled;
    // The robust solution xl + d, the residuals e = r + A d there (the linear model's),
    // their scale and weights.
    reweight(Loss::Cauchy);
    out.scale = std::sqrt(s2);
    out.x = xl + d;
    out.threshold = chi2_quantile(G, 1.0 - options.alpha);

    // Each pose's leverage and standardised residual at the robust solution (its
    // residuals e, the Jacobian A of xl): with the weighted normal matrix N = L L^T,
    // H_kk = B_k^T B_k for B = L^-1 A^T.
    weighted_gram();
    const Eigen::LLT<Eigen::MatrixXd> llt(N.selfadjointView<Eigen::Lower>());
    const bool factored = llt.info() == Eigen::Success;
    out.poses.resize(K);
    std::vector<double> q(K, kNaN);  // r^_k^T (I - w_k H_kk)^-1 r^_k: s^2 chi2_G for a clean pose
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;  // G x G, no allocation
    parallel_for(slabs, options.threads, [&](const size_t sl, int) {
        const auto [r0, n] = slab_rows(sl);
        Eigen::MatrixXd B = A.middleRows(r0, n).transpose();
        if (factored) {
            llt.matrixL().solveInPlace(B);
        }
        for (Eigen::Index k = r0 / G; k < (r0 + n) / G; ++k) {
            const auto ks = static_cast<size_t>(k);
            const auto rk = e.segment(k * G, G);
            PoseVerdict& v = out.poses[ks];
            v.weight = w[ks];
            v.distance = rk.norm();
            if (!factored) {
                v.leverage = kNaN;
                continue;
            }
            const auto Bk = B.middleCols(k * G - r0, G);
            const Small H = Bk.transpose() * Bk;
            const Small V = Small::Identity(G, G) - w[ks] * H;
            v.leverage = H.trace();
            // I - w H is positive definite for any pose that leaves the fit determined;
            // a pose the fit rests on alone (V singular) cannot be tested.
            const Eigen::LDLT<Small> vf(V);
            const double t = rk.dot(vf.solve(rk));
            q[ks] = std::isfinite(t) && vf.isPositive() ? t : kNaN;
        }
    });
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
    out.seconds = since(t0);
    return out;
}

}  // namespace rcal
